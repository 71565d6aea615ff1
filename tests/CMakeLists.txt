find_package(GTest REQUIRED)
include(GoogleTest)

# Runs the tests start store their sessions here, not in the user's data folder.
set(MICROSIM_TEST_ENV "XDG_DATA_HOME=${CMAKE_BINARY_DIR}/test-data")
# gtest_discover_tests flattens its PROPERTIES into one list, so a list-valued property
# ("a;b") there turns its second item into a property name: every property passed to
# it below holds one item (one label; the ASan options as ENVIRONMENT_MODIFICATION).

set(MICROSIM_DATA_DEFS
  MICROSIM_CH2="/usr/share/mricron/templates/ch2.nii.gz"
  MICROSIM_MRICRON_DIR="/usr/share/mricron/templates"
  MICROSIM_NIBABEL_DATA="/usr/lib/python3/dist-packages/nibabel/tests/data"
  MICROSIM_NIBABEL_DICOM="/usr/lib/python3/dist-packages/nibabel/nicom/tests/data"
  MICROSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MICROSIM_BINARY="$<TARGET_FILE:microsim>")

# Under the sanitizers this code (not hot: arguments, output, test bodies) compiles at
# -Og, which takes half -O1's time there; the libraries it drives stay at -O1.
if(NOT MICROSIM_SANITIZE STREQUAL "")
  add_compile_options(-Og)
endif()
add_library(test_support STATIC test_support.cpp fine_head.cpp)
target_link_libraries(test_support PUBLIC scene GTest::gtest)
target_compile_definitions(test_support PUBLIC ${MICROSIM_DATA_DEFS})
# Crafted hostile files, one shape per reader (tests/hostile_files.h).
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(hostile_files STATIC hostile_files.cpp)
target_include_directories(hostile_files SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_include_directories(hostile_files PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hostile_files PRIVATE gdcmMSFF ZLIB::ZLIB ${HDF5_C_LIBRARIES} microsim_warnings)

# scene: no GL, no threads
add_executable(scene_tests
  code_key_test.cpp
  input_limits_test.cpp
  config_reader_test.cpp
  nifti_test.cpp
  dicom_test.cpp
  raw_test.cpp
  phantom_test.cpp
  vessel_test.cpp
  scoring_test.cpp
  llo_encode_test.cpp
  llo_file_test.cpp
  dllo_test.cpp
  instrument_test.cpp
  label_islands_test.cpp
  field_test.cpp
)
target_link_libraries(scene_tests PRIVATE scene test_support hostile_files microsim_nifti gdcmMSFF ZLIB::ZLIB nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(scene_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS scene)

# render: GL through headless EGL (llvmpipe without a GPU), CPU reference, display order
add_executable(render_tests
  gl_test_support.cpp
  render_test.cpp
  display_order_test.cpp
  transfer_function_test.cpp
  dllo_play_test.cpp
  texture_budget_test.cpp
  level_of_detail_test.cpp
  window_placement_test.cpp
)
target_link_libraries(render_tests PRIVATE render sim test_support GTest::gtest_main)
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS render TIMEOUT 600)

# rt: lock-free buffers, loops, haptics (no GL): also built under ThreadSanitizer
add_executable(rt_tests rt_primitives_test.cpp cpu_plan_test.cpp haptic_test.cpp field_loop_test.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(rt_tests PRIVATE rt test_support GTest::gtest_main)
gtest_discover_tests(rt_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS rt TIMEOUT 300)

# the whole simulator, headless GL
add_executable(sim_tests simulator_test.cpp gl_test_support.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(sim_tests PRIVATE sim test_support GTest::gtest_main)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS sim TIMEOUT 600)

# the simulator in real windows (Xvfb in CI). LeakSanitizer is off for this program:
# Mesa's GLX driver, unloaded when the windows close, leaves a few kB it cannot name.
add_executable(screens_tests screens_test.cpp gl_test_support.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(screens_tests PRIVATE sim test_support GTest::gtest_main)
gtest_discover_tests(screens_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}"
  ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=set:detect_leaks=0:verify_asan_link_order=0:intercept_tls_get_addr=0"
  LABELS window TIMEOUT 300)

# session recordings: the HDF5 file and the recorder thread (also under ThreadSanitizer),
# and replay against the live session
# audio: the synthesiser, the WAV file, the audio thread (also under ThreadSanitizer)
add_executable(audio_tests audio_test.cpp)
target_link_libraries(audio_tests PRIVATE audio test_support GTest::gtest_main)
gtest_discover_tests(audio_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS audio)
add_executable(record_tests recorder_test.cpp)
target_link_libraries(record_tests PRIVATE record test_support hostile_files GTest::gtest_main)
gtest_discover_tests(record_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS record)
add_executable(replay_tests replay_test.cpp gl_test_support.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(replay_tests PRIVATE sim test_support GTest::gtest_main)
gtest_discover_tests(replay_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS record TIMEOUT 600)

# ... and read without microsim, as an analyst would (Debian's python3-h5py)
add_test(NAME recording_h5py
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/recording_h5py_test.py $<TARGET_FILE:microsim>
          ${PROJECT_SOURCE_DIR}/config/scenarios/phantom.json)
set_tests_properties(recording_h5py PROPERTIES LABELS "record;cli" TIMEOUT 300 ENVIRONMENT "${MICROSIM_TEST_ENV}")

# every kind of config file: typos refused, shipped files load; and the schemas in
# config/schema held to the C++ readers (Debian's python3-jsonschema)
add_executable(governor_tests frame_governor_test.cpp)
target_link_libraries(governor_tests PRIVATE sim GTest::gtest_main)
gtest_discover_tests(governor_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS sim)
add_executable(config_tests config_kinds_test.cpp)
target_link_libraries(config_tests PRIVATE sim test_support GTest::gtest_main)
gtest_discover_tests(config_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS config)
add_test(NAME config_schemas
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/config_schema_test.py $<TARGET_FILE:microsim> ${PROJECT_SOURCE_DIR}/config)
set_tests_properties(config_schemas PROPERTIES LABELS config TIMEOUT 300)
# The test command's skip gate: fails on a skip tests/allowed_skips.txt does not list.
add_test(NAME skip_gate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/skip_gate_test.sh ${PROJECT_SOURCE_DIR}/scripts/check-skips.sh)
set_tests_properties(skip_gate PROPERTIES LABELS config)

# devices: report decoding and device logic without hardware
add_executable(device_tests hid_map_test.cpp usb_gpio_test.cpp falcon_test.cpp mouse_probe_test.cpp)
target_link_libraries(device_tests PRIVATE devices test_support GTest::gtest_main)
gtest_discover_tests(device_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS devices)

# devices under umockdev: the real hidapi backend against an emulated hidraw device
find_program(UMOCKDEV_WRAPPER umockdev-wrapper REQUIRED)
pkg_check_modules(UMOCKDEV REQUIRED IMPORTED_TARGET umockdev-1.0)
add_executable(hid_umockdev_tests hid_umockdev_test.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(hid_umockdev_tests PRIVATE devices rt test_support GTest::gtest_main PkgConfig::UMOCKDEV)
add_test(NAME hid_umockdev
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0
    ${UMOCKDEV_WRAPPER} $<TARGET_FILE:hid_umockdev_tests>)
set_tests_properties(hid_umockdev PROPERTIES LABELS "devices;umockdev" TIMEOUT 120)

# ... and the real libusb transport and USB probe against an emulated USB device
add_executable(usb_umockdev_tests usb_umockdev_test.cpp falcon_umockdev_test.cpp)
target_link_libraries(usb_umockdev_tests PRIVATE devices test_support GTest::gtest_main PkgConfig::UMOCKDEV)
add_test(NAME usb_umockdev
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0
    ${UMOCKDEV_WRAPPER} $<TARGET_FILE:usb_umockdev_tests>)
set_tests_properties(usb_umockdev PROPERTIES LABELS "devices;umockdev" TIMEOUT 120)

# `microsim devices` finds the emulated device and the config that matches it.
find_program(UMOCKDEV_RUN umockdev-run REQUIRED)
set(UMD ${CMAKE_CURRENT_SOURCE_DIR}/umockdev)
add_test(NAME devices_command_umockdev
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0
    ${UMOCKDEV_RUN} --device ${UMD}/force_probe.umockdev --ioctl /dev/hidraw0=${UMD}/force_probe.ioctl
      --script /dev/hidraw0=${UMD}/force_probe.script -- $<TARGET_FILE:microsim> devices --json)
set_tests_properties(devices_command_umockdev PROPERTIES LABELS "devices;umockdev" TIMEOUT 60
  PASS_REGULAR_EXPRESSION "\"config\":\"[^\"]*generic_force_probe.json\".*\"path\":\"/dev/hidraw0\"")
add_test(NAME devices_command_usb_umockdev
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0
    ${UMOCKDEV_RUN} --device ${UMD}/usb_probe.umockdev --ioctl /dev/bus/usb/001/011=${UMD}/usb_probe.ioctl
      -- $<TARGET_FILE:microsim> devices --json)
set_tests_properties(devices_command_usb_umockdev PROPERTIES LABELS "devices;umockdev" TIMEOUT 60
  PASS_REGULAR_EXPRESSION "\"address\":11,\"backend\":\"usb\",\"bus\":1,\"config\":\"[^\"]*microsim_usb_probe.json\"")

# `microsim run` with the USB probe on libusb against the replay: it runs, reports the
# unplug as a device fault, and keeps going; and with the Falcon backend on its emulator.
add_test(NAME run_usb_umockdev
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0
    ${UMOCKDEV_RUN} --device ${UMD}/usb_probe.umockdev --ioctl /dev/bus/usb/001/011=${UMD}/usb_probe.ioctl
      -- $<TARGET_FILE:microsim> run --headless --seconds 2 --scenario ${PROJECT_SOURCE_DIR}/config/scenarios/phantom.json
         --device usb --device-config ${UMD}/usb_probe_passive.json --output ${CMAKE_CURRENT_BINARY_DIR}/run_usb)
set_tests_properties(run_usb_umockdev PROPERTIES LABELS "devices;umockdev" TIMEOUT 120
  PASS_REGULAR_EXPRESSION "device fault: disconnected")
add_test(NAME run_falcon_emulator
  COMMAND $<TARGET_FILE:microsim> run --headless --seconds 2 --scenario ${PROJECT_SOURCE_DIR}/config/scenarios/phantom.json
    --device falcon-emulator --output ${CMAKE_CURRENT_BINARY_DIR}/run_falcon)
# The emulator must bring the Falcon up (firmware upload, homing), stay connected and
# lose no edit. Timing faults are not failures here: on a loaded 2-vCPU CI machine the
# emulator's thread can miss the probe's 10 ms watchdog (a `timeout`) and the probe then
# does what it should, zero force and a report. FalconProbe.* tests those paths
# deterministically.
set_tests_properties(run_falcon_emulator PROPERTIES LABELS "devices" TIMEOUT 120
  PASS_REGULAR_EXPRESSION "probe: Novint Falcon.*0 lost.*pictures and report in"
  FAIL_REGULAR_EXPRESSION "device fault: disconnected|[1-9][0-9]* lost|microsim: error")

# the results database (SQLite)
add_executable(results_tests results_test.cpp)
target_link_libraries(results_tests PRIVATE results test_support PkgConfig::PQXX PkgConfig::SQLITE3 GTest::gtest_main)
gtest_discover_tests(results_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS results)

add_executable(cli_tests cli_test.cpp hostile_files_test.cpp progress_test.cpp)
target_link_libraries(cli_tests PRIVATE cli test_support hostile_files GTest::gtest_main)
add_dependencies(cli_tests microsim)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS cli)

if(MICROSIM_BENCH)
  add_subdirectory(bench)
endif()

set_tests_properties(config_schemas hid_umockdev usb_umockdev devices_command_umockdev devices_command_usb_umockdev run_usb_umockdev run_falcon_emulator PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}")
