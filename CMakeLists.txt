cmake_minimum_required(VERSION 3.25)
project(fluidcast VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(FLUIDCAST_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLUIDCAST_BUILD_BENCH "Build the benchmarks" ON)
option(FLUIDCAST_BUILD_GL "Build the GL client programs and renderer" ON)
option(FLUIDCAST_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

# Every dependency comes from Debian packages, found with find_package.
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Asio REQUIRED)               # cmake/FindAsio.cmake: standalone, header-only
find_package(FlatBuffers CONFIG REQUIRED)  # also imports flatbuffers::flatc
find_package(fmt CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(zstd REQUIRED)               # cmake/Findzstd.cmake
find_package(lz4 REQUIRED)                # cmake/Findlz4.cmake
find_package(PNG REQUIRED)
find_package(OpenSSL 3.0 REQUIRED)         # TLS for remote streams, through Asio's SSL streams
if(FLUIDCAST_BUILD_GL)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
  find_package(glfw3 CONFIG REQUIRED)
  find_package(glm CONFIG REQUIRED)
  find_package(Glad REQUIRED)             # cmake/FindGlad.cmake: Debian's generator, run at configure time
endif()

# Warnings as errors for project code only: one INTERFACE target that every project target links.
add_library(fluidcast_warnings INTERFACE)
add_library(fluidcast::warnings ALIAS fluidcast_warnings)
target_compile_options(fluidcast_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Woverloaded-virtual -Werror)
# GCC 12 at -O3 (release) reports false buffer overflows and overlaps inside libstdc++'s inlined
# string and vector code (GCC bugs 105329, 105651); they are not errors in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(fluidcast_warnings INTERFACE
    $<$<CONFIG:Release>:-Wno-restrict -Wno-stringop-overflow>)
endif()

include(FluidcastEmbed)

add_subdirectory(schemas)
add_subdirectory(common)
add_subdirectory(server)
if(FLUIDCAST_BUILD_GL)
  add_subdirectory(client)
endif()
if(FLUIDCAST_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(FLUIDCAST_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(FLUIDCAST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
