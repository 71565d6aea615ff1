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
  shader_source_test.cpp
  transfer_function_test.cpp
  dllo_play_test.cpp
  texture_budget_test.cpp
  level_of_detail_test.cpp
  window_placement_test.cpp
  box_merge_test.cpp
)
target_link_libraries(render_tests PRIVATE render sim test_support GTest::gtest_main)
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS render TIMEOUT 600)

# rt: lock-free buffers, loops, haptics (no GL): also built under ThreadSanitizer
add_executable(rt_tests rt_primitives_test.cpp cpu_plan_test.cpp haptic_test.cpp field_loop_test.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(rt_tests PRIVATE rt test_support GTest::gtest_main)
gtest_discover_tests(rt_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS rt TIMEOUT 300)

# the integrator's bench (rt/bench): its steps on the simulated probe in stepped time
add_executable(bench_tests probe_bench_test.cpp)
target_link_libraries(bench_tests PRIVATE probe_bench test_support GTest::gtest_main)
gtest_discover_tests(bench_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS "devices;bench" TIMEOUT 300)

# the whole simulator, headless GL
add_executable(sim_tests simulator_test.cpp gl_test_support.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(sim_tests PRIVATE sim test_support GTest::gtest_main)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${MICROSIM_TEST_ENV}" LABELS sim TIMEOUT 600)

# the simulator in real windows (Xvfb in CI). LeakSanitizer is off for this program:
# Mesa's GLX driver, unloaded when the windows close, leaves a few kB it cannot name.
add_executable(screens_tests screens_test.cpp gl_test_support.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(screens_tests PRIVATE sim test_support PkgConfig::IMGUI GTest::gtest_main)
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

# The integrator's bench through the command line: the Falcon emulator (every step, each
# wrong fixture named, the written config round trip), the HID probe under umockdev
# (a recording of an integrator's moves on the bench's timeline), and the simulated probe.
set(PT ${CMAKE_CURRENT_SOURCE_DIR}/probe_test)
set(PT_OUT ${CMAKE_CURRENT_BINARY_DIR}/probe_test)
file(MAKE_DIRECTORY ${PT_OUT})
add_custom_command(OUTPUT ${PT_OUT}/hid_bench.script
  COMMAND /usr/bin/python3 ${PT}/make_hid_bench_script.py ${PT_OUT}/hid_bench.script
  DEPENDS ${PT}/make_hid_bench_script.py COMMENT "the HID probe's bench recording")
# The USB probe's: a clean one for the reports step (an ioctl replay is reaped as fast as
# the backend asks, not on a timeline, so the steps that follow moves are the HID
# recording's, the emulator's and the simulated probe's).
add_custom_command(OUTPUT ${PT_OUT}/usb_bench.ioctl ${PT_OUT}/usb_bench.umockdev
  COMMAND /usr/bin/python3 ${UMD}/make_usb_probe.py --bench ${PT_OUT}/usb_bench
  DEPENDS ${UMD}/make_usb_probe.py COMMENT "the USB probe's bench recording")
add_custom_target(probe_test_recordings ALL DEPENDS ${PT_OUT}/hid_bench.script ${PT_OUT}/usb_bench.ioctl)
function(probe_test name status)
  cmake_parse_arguments(A "" "" "EXPECT;COMMAND" ${ARGN})
  add_test(NAME probe_test_${name} COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0
    ${PT}/expect.sh ${status} ${A_EXPECT} -- ${A_COMMAND})
  set_tests_properties(probe_test_${name} PROPERTIES LABELS "devices;bench" TIMEOUT 180 ENVIRONMENT "${MICROSIM_TEST_ENV}")
endfunction()
# (Each wrong fixture runs only the steps that catch it. The Falcon configs here are the
# shipped one with its watchdog at 50 ms, not 10: on a loaded 2-vCPU CI machine the
# backend's device thread can miss 10 ms; timeouts more than five times or over 5 % of a
# step fail it, as they should on a real device.)
set(PT_FALCON $<TARGET_FILE:microsim> probe-test --device falcon-emulator)
probe_test(falcon_good 0 EXPECT "PASS  stability" "all checks passed"
  COMMAND ${PT_FALCON} --script ${PROJECT_SOURCE_DIR}/config/bench/emulated.json --device-config ${PT}/falcon_good.json
    --report ${PT_OUT}/falcon_good.txt
    --json ${PT_OUT}/falcon_good.json)
probe_test(falcon_x_inverted 1 EXPECT "FAIL: axis x is inverted: moving 40 mm along \\+x moved the report -40"
  COMMAND ${PT_FALCON} --script ${PT}/falcon_axes.bench.json --device-config ${PT}/falcon_x_inverted.json --report ${PT_OUT}/falcon_x.txt)
probe_test(falcon_force_y_flipped 1 EXPECT "FAIL: force y is inverted"
  COMMAND ${PT_FALCON} --script ${PT}/falcon_force_direction.bench.json --device-config ${PT}/falcon_force_y_flipped.json
    --report ${PT_OUT}/falcon_fy.txt)
# (The true motor scale is 0.1, printed to four figures: "0.1" itself, or 0.096..0.104.)
probe_test(falcon_motor_scale_doubled 1 EXPECT "FAIL: force scale: the device renders 0.(48|49|50|51|52)x the force commanded: geometry.newton_mm_per_count 0.2 should be 0.(09[6-9][0-9]*|1|10[0-4][0-9]*)$"
  COMMAND ${PT_FALCON} --script ${PT}/falcon_force_scale.bench.json --device-config ${PT}/falcon_motor_scale_doubled.json
    --report ${PT_OUT}/falcon_ms.txt)
add_test(NAME probe_test_write_config_roundtrip COMMAND ${PT}/roundtrip.sh $<TARGET_FILE:microsim> ${PROJECT_SOURCE_DIR} ${PT_OUT}/roundtrip)
set_tests_properties(probe_test_write_config_roundtrip PROPERTIES LABELS "devices;bench" TIMEOUT 240 ENVIRONMENT "${MICROSIM_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "roundtrip: written, checked, passed, and ran a session")
probe_test(sim 0 EXPECT "PASS  force_scale" "all checks passed"
  COMMAND $<TARGET_FILE:microsim> probe-test --device sim --script ${PT}/falcon_force_scale.bench.json)
# Ctrl+C in the middle of a step: the force off, the report says so, exit 130.
probe_test(ctrl_c 130 EXPECT "interrupted: the probe was left in its safe state"
  COMMAND timeout --preserve-status -s INT 3 $<TARGET_FILE:microsim> probe-test --device sim
    --script ${PROJECT_SOURCE_DIR}/config/bench/emulated.json)
set(PT_HID ${UMOCKDEV_RUN} --device ${UMD}/force_probe.umockdev --ioctl /dev/hidraw0=${UMD}/force_probe.ioctl
  --script /dev/hidraw0=${PT_OUT}/hid_bench.script -- $<TARGET_FILE:microsim> probe-test --device hid --script ${PT}/hid.bench.json)
probe_test(hid_good 0 EXPECT "buttons pressed: cut clutch" "all checks passed"
  COMMAND ${PT_HID} --device-config ${PROJECT_SOURCE_DIR}/config/devices/generic_force_probe.json --report ${PT_OUT}/hid_good.txt)
probe_test(hid_y_inverted 1 EXPECT "FAIL: axis y is inverted"
  COMMAND ${PT_HID} --device-config ${PT}/hid_y_inverted.json --report ${PT_OUT}/hid_y.txt)
probe_test(hid_x_doubled 1 EXPECT "FAIL: axis x scale: (79|80).[0-9] mm reported for 40 mm moved \\((1.9[89]|2.0[0-2])x"
  COMMAND ${PT_HID} --device-config ${PT}/hid_x_doubled.json --report ${PT_OUT}/hid_x.txt)
probe_test(hid_xy_swapped 1 EXPECT "FAIL: axis x: moving along \\+x showed on y" "x and y are swapped"
  COMMAND ${PT_HID} --device-config ${PT}/hid_xy_swapped.json --report ${PT_OUT}/hid_xy.txt)
# The mouse: its pad window under Xvfb, the emulated integrator warping the X pointer.
probe_test(mouse 0 EXPECT "\\+x: \\+(39|40).[0-9] mm reported for 40 mm moved" "skip  force_direction" "all checks passed"
  COMMAND xvfb-run -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:microsim> probe-test --device mouse --script ${PT}/mouse.bench.json)
probe_test(usb_good 0 EXPECT "0 malformed" "buttons pressed: cut clutch" "all checks passed"
  COMMAND ${UMOCKDEV_RUN} --device ${PT_OUT}/usb_bench.umockdev --ioctl /dev/bus/usb/001/011=${PT_OUT}/usb_bench.ioctl --
    $<TARGET_FILE:microsim> probe-test --device usb --device-config ${UMD}/usb_probe_passive.json --script ${PT}/usb.bench.json
    --report ${PT_OUT}/usb_good.txt)
probe_test(usb_faulty 1 EXPECT "FAIL: the device reported disconnected" "malformed report.*packets failed their checks"
  COMMAND ${UMOCKDEV_RUN} --device ${UMD}/usb_probe.umockdev --ioctl /dev/bus/usb/001/011=${UMD}/usb_probe.ioctl --
    $<TARGET_FILE:microsim> probe-test --device usb --device-config ${UMD}/usb_probe_passive.json --script ${PT}/usb.bench.json
    --report ${PT_OUT}/usb_faulty.txt)
# The Falcon emulator's bench judges the device's timing, as an integrator would on a quiet
# PC: beside another test both vCPUs are busy, and the host then takes one away for 50 ms
# or more, SCHED_FIFO or not (the device thread silent while the loop runs on). They run
# alone.
set_tests_properties(probe_test_falcon_good probe_test_falcon_x_inverted probe_test_falcon_force_y_flipped
  probe_test_falcon_motor_scale_doubled probe_test_write_config_roundtrip PROPERTIES RUN_SERIAL TRUE)
set_tests_properties(probe_test_hid_good probe_test_usb_good probe_test_usb_faulty PROPERTIES LABELS "devices;bench;umockdev")
# Each wrong-config fixture runs the same code as its good sibling on other figures: the
# normal build runs them all; ASan+UBSan runs the good ones (scripts/test.sh: -LE fixture).
set_tests_properties(probe_test_hid_y_inverted probe_test_hid_x_doubled probe_test_hid_xy_swapped
  PROPERTIES LABELS "devices;bench;umockdev;fixture")
set_tests_properties(probe_test_falcon_x_inverted probe_test_falcon_force_y_flipped probe_test_falcon_motor_scale_doubled
  PROPERTIES LABELS "devices;bench;fixture")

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

# An installed tree (cmake --install) runs from any working directory; a scenario copied
# with its files runs from its new folder; --config-dir and MICROSIM_CONFIG choose the
# config; a missing file is named with its key and path.
add_test(NAME install_tree COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_tree.sh ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_tree)
set_tests_properties(install_tree PROPERTIES LABELS "cli;install" TIMEOUT 300 ENVIRONMENT "${MICROSIM_TEST_ENV}"
  PASS_REGULAR_EXPRESSION "install_tree: installed, ran from")

# A shader with an error fails the build's glslangValidator check, naming its .glsl file
# and line (render/shaders/check_shaders.cpp with tests/shaders/broken_octant.frag in
# place of octant.frag: its line 3 lacks a semicolon, so glslang stops at line 4's "o").
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/shader_check_broken)
add_test(NAME shaders_broken_file_is_named
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0
    ${CMAKE_CURRENT_SOURCE_DIR}/probe_test/expect.sh 1 "ERROR: render/shaders/octant.frag:4: .* syntax error" "[1-9][0-9]* failed"
    -- $<TARGET_FILE:check_shaders> ${GLSLANG_VALIDATOR} ${CMAKE_CURRENT_BINARY_DIR}/shader_check_broken
    --replace render/shaders/octant.frag ${CMAKE_CURRENT_SOURCE_DIR}/shaders/broken_octant.frag)
set_tests_properties(shaders_broken_file_is_named PROPERTIES LABELS render TIMEOUT 120)
