cmake_minimum_required(VERSION 3.25)
project(microsim VERSION 0.1.0 LANGUAGES C CXX)

# One target per top-level folder, linking downward only:
#   scene   volumes, LLO/DLLO, cutting, tissue, scoring (no threads, no GL)
#   devices probe I/O (knows nothing of render)
#   render  GL octant renderer, CPU reference renderer
#   rt      threads, loops, lock-free buffers, the microsim executable

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(MICROSIM_WERROR "Treat warnings as errors" OFF)
set(MICROSIM_SANITIZE "" CACHE STRING "Sanitizer build: '', 'address' (ASan+UBSan) or 'thread' (TSan)")
option(MICROSIM_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(MICROSIM_BENCH "Build Google Benchmark targets" ON)
option(MICROSIM_TESTS "Build tests" ON)

add_library(microsim_warnings INTERFACE)
target_compile_options(microsim_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(MICROSIM_WERROR)
  target_compile_options(microsim_warnings INTERFACE -Werror)
endif()

if(MICROSIM_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(MICROSIM_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT MICROSIM_SANITIZE STREQUAL "")
  message(FATAL_ERROR "MICROSIM_SANITIZE must be '', 'address' or 'thread'")
endif()
# Sanitizer and fuzz builds compile at -O1 with line tables only (-g1): their reports
# still name file and line, and they build in half the time of -O2 -g (measured on
# the CLI and the tests, docs/BENCHMARKS.md). These come after the build type's flags.
if(NOT MICROSIM_SANITIZE STREQUAL "" OR MICROSIM_FUZZ)
  add_compile_options(-O1 -g1)
endif()
if(MICROSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MICROSIM_FUZZ needs clang (configure with CXX=clang++-14 CC=clang-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GDCM REQUIRED)
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
pkg_check_modules(OPENAL REQUIRED IMPORTED_TARGET openal)  # OpenAL Soft: the instruments' sound
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx)
# Dear ImGui: Debian ships the library, and its GLFW and OpenGL 3 backends only as
# example sources; render/ builds those two from where the package puts them.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
set(MICROSIM_IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends CACHE PATH
    "Where libimgui-dev puts the GLFW and OpenGL 3 backend sources")
if(NOT EXISTS ${MICROSIM_IMGUI_BACKENDS}/imgui_impl_glfw.cpp)
  message(FATAL_ERROR "Dear ImGui's backend sources are not in ${MICROSIM_IMGUI_BACKENDS} (install libimgui-dev)")
endif()
find_package(Threads REQUIRED)

# Debian 12's NIFTIConfig.cmake points znz at a wrong path: link by name.
find_path(NIFTI_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI2_LIBRARY nifti2 REQUIRED)
find_library(ZNZ_LIBRARY znz REQUIRED)
add_library(microsim_nifti INTERFACE)
target_include_directories(microsim_nifti SYSTEM INTERFACE ${NIFTI_INCLUDE_DIR})
target_link_libraries(microsim_nifti INTERFACE ${NIFTI2_LIBRARY} ${ZNZ_LIBRARY} ZLIB::ZLIB m)

# The binary finds its config folder beside itself (rt/sim/config_dir.h): an installed
# tree has <prefix>/bin/microsim and <prefix>/share/microsim/config; a build tree has
# build/rt/microsim and this link, build/share/microsim/config, to the checkout's config.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/microsim)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/config ${CMAKE_BINARY_DIR}/share/microsim/config SYMBOLIC)

add_subdirectory(devices/lockfree)  # header-only: the devices' and rt's thread hand-overs
add_subdirectory(scene)
add_subdirectory(devices)
add_subdirectory(render)
add_subdirectory(rt)

if(MICROSIM_TESTS OR MICROSIM_FUZZ)
  enable_testing()
endif()
if(MICROSIM_TESTS)
  add_subdirectory(tests)
endif()
if(MICROSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# `cmake --install build --prefix P`: the binary in P/bin, the configs in
# P/share/microsim/config (where the binary looks), the docs in P/share/doc/microsim.
include(GNUInstallDirs)
install(TARGETS microsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/microsim/config
        PATTERN "*.probe-test.txt" EXCLUDE)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
