// The instruments' sound (rt/audio): the synthesiser against figures that do not come
// from it (the burr's rotation from its rpm, a tone's frequency, the flatness of white
// noise), the WAV file as its format says, and the audio thread following the haptic
// thread's parameters without a lock (also run under ThreadSanitizer).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <thread>
#include <vector>

#include "devices/clock.h"
#include "rt/audio/instrument_synth.h"
#include "rt/audio/sound_thread.h"
#include "tests/live_sound.h"
#include "rt/audio/sound_track.h"
#include "rt/audio/wav_file.h"
#include "scene/error.h"
#include "tests/spectrum.h"
#include "tests/test_support.h"

namespace microsim {
namespace {

using test::le16;
using test::le32;
using test::peakHz;
using test::power;
using test::rms;

constexpr double kFs = 48000.0;

std::vector<float> render(const SoundParams& p, double seconds, double proximity = 0.0, SynthSettings s = {}) {
  s.sample_rate = kFs;
  InstrumentSynth synth(s);
  std::vector<float> out(size_t(seconds * kFs));
  // Settle first: the ramps and the drill's spin are not what is measured.
  std::vector<float> warm(size_t(0.1 * kFs));
  synth.render(p, proximity, warm.data(), warm.size());
  synth.render(p, proximity, out.data(), out.size());
  return out;
}

// Spectral flatness (geometric over arithmetic mean of the power) and centroid over a
// band, on a 50 Hz grid: 1 for white noise, near 0 for a tone.
struct Spectrum {
  double flatness, centroid_hz;
};
Spectrum spectrum(const std::vector<float>& x, double lo, double hi) {
  double log_sum = 0.0, sum = 0.0, weighted = 0.0;
  int n = 0;
  for (double f = lo; f <= hi; f += 50.0, ++n) {
    const double p = power(x, f) + 1e-30;
    log_sum += std::log(p);
    sum += p;
    weighted += f * p;
  }
  return {std::exp(log_sum / n) / (sum / n), weighted / sum};
}

SoundParams drill(double speed, double load, bool cutting = false, double hardness = 0.0) {
  SoundParams p;
  p.drill_speed = speed;
  p.drill_rot_hz = 60000.0 / 60.0;  // the shipped drill's 60,000 rpm
  p.drill_load = load;
  p.cutting = cutting;
  p.cut_hardness = hardness;
  return p;
}

TEST(InstrumentSynth, SilentWhileTheDrillIsOff) {
  EXPECT_EQ(rms(render(SoundParams{}, 0.5)), 0.0);
  // After a spin-down the drill falls silent again, without a click on the way.
  InstrumentSynth synth(SynthSettings{});
  std::vector<float> on(24000), off(48000);
  synth.render(drill(1.0, 0.0), 0.0, on.data(), on.size());
  synth.render(SoundParams{}, 0.0, off.data(), off.size());
  EXPECT_LT(rms(std::vector<float>(off.end() - 4800, off.end())), 1e-4);
  double jump = 0.0;
  for (size_t i = 1; i < off.size(); ++i) jump = std::max(jump, double(std::abs(off[i] - off[i - 1])));
  EXPECT_LT(jump, 0.25) << "a click when the drill stopped";
}

TEST(InstrumentSynth, TheFundamentalIsTheBurrsRotation) {
  // 60,000 rpm is 1000 revolutions a second; the whine's strongest line is there, with
  // its second harmonic at 2000 Hz above the noise between them.
  const std::vector<float> x = render(drill(1.0, 0.0), 0.5);
  EXPECT_NEAR(peakHz(x, 200.0, 4000.0), 1000.0, 2.0);
  EXPECT_GT(power(x, 2000.0), 100.0 * power(x, 1500.0));
  // Half speed (spinning up): half the pitch.
  EXPECT_NEAR(peakHz(render(drill(0.5, 0.0), 0.5), 200.0, 4000.0), 500.0, 2.0);
}

TEST(InstrumentSynth, ThePitchFallsUnderLoad) {
  const double free_hz = peakHz(render(drill(1.0, 0.0), 0.5), 200.0, 1500.0);
  const double half_hz = peakHz(render(drill(1.0, 0.5), 0.5), 200.0, 1500.0);
  const double stall_hz = peakHz(render(drill(1.0, 1.0), 0.5), 200.0, 1500.0);
  EXPECT_LT(half_hz, free_hz - 50.0);
  EXPECT_LT(stall_hz, half_hz - 50.0);
  // A DC motor's speed falls linearly with its torque: the three lie on one line.
  EXPECT_NEAR(free_hz - half_hz, half_hz - stall_hz, 6.0);
}

TEST(InstrumentSynth, TheAspiratorHissesBroadlyAndRisesWhenCovered) {
  SoundParams free;
  free.aspirator_on = true;
  SoundParams covered = free;
  covered.occlusion = 1.0;
  const std::vector<float> a = render(free, 0.5), b = render(covered, 0.5);
  EXPECT_GT(rms(a), 0.02);
  // Broadband: far flatter than the drill's tone, which is near 0.
  const Spectrum sa = spectrum(a, 500.0, 10000.0), sb = spectrum(b, 500.0, 10000.0);
  const Spectrum tone = spectrum(render(drill(1.0, 0.0), 0.5), 500.0, 10000.0);
  EXPECT_GT(sa.flatness, 0.3);
  EXPECT_LT(tone.flatness, 0.05);
  EXPECT_GT(sb.centroid_hz, 1.3 * sa.centroid_hz) << "covered, the hiss should rise";
}

TEST(InstrumentSynth, TheAspiratorFallsWhenItTakesUpBlood) {
  SoundParams free;
  free.aspirator_on = true;
  SoundParams wet = free;
  wet.fluid = 1.0;
  const Spectrum sa = spectrum(render(free, 0.5), 500.0, 10000.0), sb = spectrum(render(wet, 0.5), 500.0, 10000.0);
  EXPECT_LT(sb.centroid_hz, 0.85 * sa.centroid_hz) << "in blood, the hiss should fall";
  EXPECT_GT(sb.flatness, 0.2) << "still a rush of noise, not a tone";
}

TEST(InstrumentSynth, CuttingBoneSoundsBrighterThanSoftTissue) {
  // The cutting noise above the drill's harmonics (5 kHz .. 16 kHz).
  const Spectrum bone = spectrum(render(drill(1.0, 0.5, true, 1.0), 0.5), 6000.0, 16000.0);
  const Spectrum brain = spectrum(render(drill(1.0, 0.5, true, 0.17), 0.5), 6000.0, 16000.0);
  EXPECT_GT(bone.centroid_hz, brain.centroid_hz + 500.0);
  const double bone_level = rms(render(drill(1.0, 0.5, true, 1.0), 0.5));
  const double idle_level = rms(render(drill(1.0, 0.5, false, 1.0), 0.5));
  EXPECT_GT(bone_level, 1.2 * idle_level) << "cutting should add its noise";
}

TEST(InstrumentSynth, WarningTonesSoundAtTheirPitchAndCanBeSwitchedOff) {
  SoundParams over;
  over.over_limit = true;
  const std::vector<float> near = render(SoundParams{}, 1.0, 1.0), force = render(over, 1.0);
  EXPECT_NEAR(peakHz(near, 500.0, 2000.0), 880.0, 2.0);
  EXPECT_NEAR(peakHz(force, 500.0, 2000.0), 1320.0, 2.0);
  SynthSettings quiet;
  quiet.proximity_tone = false;
  quiet.force_tone = false;
  EXPECT_EQ(rms(render(SoundParams{}, 0.5, 1.0, quiet)), 0.0);
  EXPECT_EQ(rms(render(over, 0.5, 0.0, quiet)), 0.0);
}

// The WAV header as the RIFF/WAVE format defines it, read byte by byte (tests/spectrum.h).
TEST(WavFile, HoldsThePcmItWasGivenUnderAStandardHeader) {
  test::TempDir dir;
  const std::string path = dir.file("t.wav");
  {
    WavFile w(path, 48000, "--audio-out");
    const std::vector<float> ramp = {0.0f, 0.5f, -0.5f, 1.0f, -1.0f, 2.0f};
    w.append(ramp.data(), ramp.size());
    ASSERT_TRUE(w.close());
  }
  std::ifstream in(path, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), {});
  ASSERT_EQ(b.size(), 44u + 12u);
  EXPECT_EQ(b.substr(0, 4), "RIFF");
  EXPECT_EQ(le32(b, 4), 36u + 12u);
  EXPECT_EQ(b.substr(8, 8), "WAVEfmt ");
  EXPECT_EQ(le16(b, 20), 1);  // PCM
  EXPECT_EQ(le16(b, 22), 1);  // mono
  EXPECT_EQ(le32(b, 24), 48000u);
  EXPECT_EQ(le16(b, 34), 16);
  EXPECT_EQ(b.substr(36, 4), "data");
  EXPECT_EQ(le32(b, 40), 12u);
  const int16_t want[6] = {0, 16384, -16384, 32767, -32767, 32767};  // clamped to full scale
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(int16_t(le16(b, 44 + 2 * size_t(i))), want[i], 1) << i;
}

TEST(WavFile, APathThatCannotBeWrittenIsRefusedNamingTheFlag) {
  try {
    WavFile w("/nonexistent-folder/x.wav", 48000, "--audio-out");
    FAIL() << "opened";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--audio-out: cannot write '/nonexistent-folder/x.wav'"), std::string::npos)
        << e.what();
  }
}

TEST(SoundTrack, TheSameTicksGiveTheSameSamples) {
  test::TempDir dir;
  for (const char* name : {"a.wav", "b.wav"}) {
    SoundTrack t(SynthSettings{}, dir.file(name), 3.0);
    for (int64_t ms = 0; ms < 500; ++ms) {
      SoundParams p = drill(std::min(1.0, double(ms) / 150.0), ms > 300 ? 0.6 : 0.0, ms > 300, 1.0);
      p.time_ns = ms * 1000000;
      t.advanceTo(p, ms > 400 ? 1.0 : -1.0);
    }
    ASSERT_TRUE(t.finish());
    EXPECT_EQ(t.samples(), 99u * SoundTrack::kBlock);  // whole 5 ms blocks up to 0.499 s
  }
  std::ifstream a(dir.file("a.wav"), std::ios::binary), b(dir.file("b.wav"), std::ios::binary);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(a)), {}), std::string((std::istreambuf_iterator<char>(b)), {}));
}

// A 1 kHz publisher stands in for the haptic thread; the audio thread writes a file on
// the session's clock. Neither waits for the other (TSan checks the hand-over).
TEST(SoundThread, FollowsTheHapticThreadsParametersOnTheSessionsClock) {
  test::TempDir dir;
  LatestValue<SoundParams> params;
  LatestValue<double> vessel;
  SoundSettings s;
  s.live = false;
  s.wav_path = dir.file("s.wav");
  SoundThread sound(s, params, vessel);
  sound.start();
  std::thread haptic([&] {
    for (int64_t ms = 0; ms <= 600; ++ms) {
      SoundParams p = ms >= 300 ? drill(1.0, 0.0) : SoundParams{};
      p.time_ns = ms * 1000000;
      params.publish(p);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));  // about the haptic rate
    }
  });
  haptic.join();
  sound.stop();
  const SoundReport r = sound.report();
  EXPECT_TRUE(r.warning.empty()) << r.warning;
  EXPECT_EQ(r.wav_samples, 120u * SoundTrack::kBlock);  // 0.6 s of session time in 5 ms blocks
  const std::vector<float> wav = test::readWav(s.wav_path);
  ASSERT_EQ(wav.size(), r.wav_samples);
  const auto segment = [&](double from_s, double to_s) { return test::segment(wav, from_s, to_s); };
  // The session's time is the file's: silence before 0.3 s (less the blocks the thread
  // may have rendered with newer parameters, had it slept long), the drill after.
  EXPECT_EQ(rms(segment(0.0, 0.2)), 0.0);
  EXPECT_NEAR(peakHz(segment(0.4, 0.6), 200.0, 4000.0), 1000.0, 6.0);
}

// Through OpenAL Soft's null backend (a device that plays into nothing at the real
// rate): the live path opens, plays, and measures how long a change takes to sound.
TEST(SoundThread, PlaysThroughOpenAlAndMeasuresItsLatency) {
  test::LiveSound live(/*force_null=*/true);
  const SoundReport r = live.play(400, [](int) { return drill(1.0, 0.2); });
  ASSERT_TRUE(r.played) << r.warning;
  EXPECT_GT(r.blocks, 40u);
  EXPECT_GT(r.latency_p50_ms, 0.0);
  EXPECT_GT(r.device_latency_ms, 0.0);
}

}  // namespace
}  // namespace microsim
