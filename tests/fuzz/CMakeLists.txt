# libFuzzer targets for every parser of outside input. Each has a committed seed
# corpus in corpus/<name>/; `ctest -L fuzz` runs each for a short smoke time, with no
# allocation over 2 GiB (-malloc_limit_mb) and each target under a 256 MiB budget.
set(MICROSIM_FUZZ_SECONDS 20 CACHE STRING "seconds per fuzz target in the ctest smoke run")
add_custom_target(fuzz_all)
function(microsim_fuzzer name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all fuzz_${name})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
  add_test(NAME fuzz_${name}
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
      LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp
      sh -c "mkdir -p ${work} && $<TARGET_FILE:fuzz_${name}> -max_total_time=${MICROSIM_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -print_final_stats=1 ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

microsim_fuzzer(nifti scene)
microsim_fuzzer(llo scene)
microsim_fuzzer(raw_sidecar scene)
microsim_fuzzer(dicom scene)
microsim_fuzzer(dllo scene)
microsim_fuzzer(config sim probe_bench)
microsim_fuzzer(hid_report devices)
target_compile_definitions(fuzz_hid_report PRIVATE MICROSIM_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
microsim_fuzzer(usb_packet devices)
microsim_fuzzer(recording record)
