find_package(benchmark REQUIRED)
add_executable(bench_llo bench_llo.cpp)
target_link_libraries(bench_llo PRIVATE scene benchmark::benchmark)
target_compile_definitions(bench_llo PRIVATE MICROSIM_CH2="/usr/share/mricron/templates/ch2.nii.gz")
