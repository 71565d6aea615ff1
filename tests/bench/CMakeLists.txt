find_package(benchmark REQUIRED)
add_executable(bench_llo bench_llo.cpp)
target_link_libraries(bench_llo PRIVATE scene benchmark::benchmark)
target_compile_definitions(bench_llo PRIVATE MICROSIM_CH2="/usr/share/mricron/templates/ch2.nii.gz")

add_executable(bench_render bench_render.cpp ../fine_head.cpp)
target_link_libraries(bench_render PRIVATE render sim benchmark::benchmark)
target_compile_definitions(bench_render PRIVATE MICROSIM_CH2="/usr/share/mricron/templates/ch2.nii.gz"
  MICROSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_dllo bench_dllo.cpp)
target_link_libraries(bench_dllo PRIVATE render sim benchmark::benchmark)
target_compile_definitions(bench_dllo PRIVATE MICROSIM_NIBABEL_DATA="/usr/lib/python3/dist-packages/nibabel/tests/data")

# The haptic tick with an instrument in contact (shape contact, wear, the edit record).
add_executable(bench_haptics bench_haptics.cpp $<TARGET_OBJECTS:alloc_count>)
target_link_libraries(bench_haptics PRIVATE sim benchmark::benchmark)
target_compile_definitions(bench_haptics PRIVATE MICROSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The instruments' sound: synthesis cost and the latency to the device (OpenAL's null backend).
add_executable(bench_audio bench_audio.cpp)
target_link_libraries(bench_audio PRIVATE audio benchmark::benchmark)
target_compile_definitions(bench_audio PRIVATE MICROSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
