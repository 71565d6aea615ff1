#include "devices/audio/audio_out.h"

#include <AL/al.h>
#include <AL/alc.h>
#include <AL/alext.h>

#include <cstdlib>

#include "devices/probe.h"

namespace microsim {

AudioOut::AudioOut(int sample_rate, int buffers, const std::string& alsoft_conf) : rate_(sample_rate) {
  if (!alsoft_conf.empty()) ::setenv("ALSOFT_CONF", alsoft_conf.c_str(), 0);  // before OpenAL reads its config
  ALCdevice* dev = alcOpenDevice(nullptr);
  if (!dev) throw DeviceError("no audio device (OpenAL Soft found no backend to play through)");
  const ALCint attrs[] = {ALC_FREQUENCY, sample_rate, 0};
  ALCcontext* ctx = alcCreateContext(dev, attrs);
  if (!ctx || !alcMakeContextCurrent(ctx)) {
    if (ctx) alcDestroyContext(ctx);
    alcCloseDevice(dev);
    throw DeviceError("the audio device would not take a context");
  }
  device_ = dev;
  context_ = ctx;
  const ALCchar* n = alcGetString(dev, ALC_DEVICE_SPECIFIER);
  name_ = n ? n : "OpenAL device";
  alGenSources(1, &source_);
  free_.resize(size_t(buffers));
  alGenBuffers(ALsizei(buffers), free_.data());
  if (alGetError() != AL_NO_ERROR) {
    alcMakeContextCurrent(nullptr);
    alcDestroyContext(ctx);
    alcCloseDevice(dev);
    throw DeviceError("OpenAL could not make the audio source and its buffers");
  }
}

AudioOut::~AudioOut() {
  alSourceStop(source_);
  ALint queued = 0;
  alGetSourcei(source_, AL_BUFFERS_QUEUED, &queued);
  while (queued-- > 0) {
    ALuint b = 0;
    alSourceUnqueueBuffers(source_, 1, &b);
    free_.push_back(b);
  }
  alDeleteSources(1, &source_);
  alDeleteBuffers(ALsizei(free_.size()), free_.data());
  alcMakeContextCurrent(nullptr);
  alcDestroyContext(static_cast<ALCcontext*>(context_));
  alcCloseDevice(static_cast<ALCdevice*>(device_));
}

int AudioOut::freeBuffers() noexcept {
  ALint done = 0;
  alGetSourcei(source_, AL_BUFFERS_PROCESSED, &done);
  while (done-- > 0 && free_.size() < free_.capacity()) {
    ALuint b = 0;
    alSourceUnqueueBuffers(source_, 1, &b);
    free_.push_back(b);  // within the capacity reserved at construction
  }
  return int(free_.size());
}

bool AudioOut::queue(const int16_t* samples, size_t n) noexcept {
  if (free_.empty()) return false;
  const ALuint b = free_.back();
  alBufferData(b, AL_FORMAT_MONO16, samples, ALsizei(n * sizeof(int16_t)), rate_);
  alSourceQueueBuffers(source_, 1, &b);
  if (alGetError() != AL_NO_ERROR) return false;
  free_.pop_back();
  ALint state = 0;
  alGetSourcei(source_, AL_SOURCE_STATE, &state);
  if (state != AL_PLAYING) {
    if (started_) ++underruns_;  // the queue ran dry: the device stopped the source
    started_ = true;
    alSourcePlay(source_);
  }
  return alGetError() == AL_NO_ERROR;
}

double AudioOut::deviceLatencyS() noexcept {
  if (!alIsExtensionPresent("AL_SOFT_source_latency")) return 0.0;
  auto get = reinterpret_cast<LPALGETSOURCEDVSOFT>(alGetProcAddress("alGetSourcedvSOFT"));
  if (!get) return 0.0;
  ALdouble v[2] = {0.0, 0.0};  // offset [s], latency [s]
  get(source_, AL_SEC_OFFSET_LATENCY_SOFT, v);
  return alGetError() == AL_NO_ERROR ? double(v[1]) : 0.0;
}

}  // namespace microsim
