add_library(scene STATIC
  error.cpp
  input_limits.cpp
  isolated_read.cpp
  config_reader.cpp
  volume.cpp
  volume_window.cpp
  nifti_io.cpp
  dicom_reader.cpp
  raw_reader.cpp
  phantom.cpp
  vessel.cpp
  volume_source.cpp
  byte_io.h
  llo.cpp
  llo_encode.cpp
  llo_file.cpp
  llo_checksum.cpp
  checksum.cpp
  tissue.cpp
  cutting.cpp
  instruments/instrument.cpp
  instruments/contact_field.cpp
  instruments/shape_contact.cpp
  instruments/wear.cpp
  scoring.cpp
  metrics.cpp
  proximity.cpp
  volume4d.cpp
  dllo.cpp
  border_mask.cpp
  label_islands.cpp
  dllo_file.cpp
  dllo_encode.cpp
  mapped_file.cpp
  section_file.cpp
  fluid/field_grid.cpp
  fluid/pool_flow.cpp
  fluid/operating_field.cpp
)
target_include_directories(scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(scene
  PUBLIC microsim_warnings
  # nlohmann/json shows in scene/config_reader.h: the targets that parse configs
  # (devices, render, sim) link it themselves; rt, which parses none, does not.
  PRIVATE nlohmann_json::nlohmann_json microsim_nifti gdcmMSFF ZLIB::ZLIB)
