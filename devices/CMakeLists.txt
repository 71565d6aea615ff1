add_library(devices STATIC
  probe.cpp
  calibration.cpp
  probe_factory.cpp
  device_thread.cpp
  sim_probe.cpp
  mouse_probe.cpp
  hid_map.cpp
  hid_probe.cpp
  usb_protocol.cpp
  usb_link.cpp
  usb_config.cpp
  usb_probe.cpp
  port_upkeep.cpp
  config_fields.cpp
  falcon_protocol.cpp
  falcon_kinematics.cpp
  falcon_setup.cpp
  falcon_probe.cpp
  falcon_emulator.cpp
  gpio.cpp
  audio/audio_out.cpp
)
target_include_directories(devices PUBLIC ${PROJECT_SOURCE_DIR})
# devices uses scene only for InputError (bad config files); it knows nothing of render.
target_link_libraries(devices PUBLIC scene lockfree microsim_warnings Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::HIDAPI PkgConfig::GPIOD PkgConfig::OPENAL
  PUBLIC PkgConfig::LIBUSB)
