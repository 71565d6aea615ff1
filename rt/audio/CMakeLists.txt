# audio: the instruments' sound, synthesised on its own thread from what the haptic
# thread publishes, played through OpenAL Soft (devices/audio/audio_out) and written to WAV.
add_library(audio STATIC instrument_synth.cpp wav_file.cpp sound_track.cpp sound_thread.cpp)
target_link_libraries(audio PUBLIC rt devices microsim_warnings Threads::Threads)
