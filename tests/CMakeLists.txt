# Tests mirror the tree; each folder registers its own with CTest. GL tests carry the label `gl`.
find_package(GTest REQUIRED)
include(GoogleTest)

# fluidcast_test(<name> SOURCES ... LIBS ... [LABELS <label>]): one GoogleTest executable.
# One label per executable: gtest_discover_tests (CMake 3.25) cannot carry a list-valued property.
function(fluidcast_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock fluidcast::warnings)
  target_compile_definitions(${name} PRIVATE
    FLUIDCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FLUIDCAST_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # The shipped instruction set: tests may then assert that its SIMD paths are the ones that ran.
  if(CMAKE_CXX_FLAGS MATCHES "-march=(x86-64-v[234]|native)")
    target_compile_definitions(${name} PRIVATE FLUIDCAST_EXPECT_SIMD=1)
  endif()
  set(_labels unit)
  if(T_LABELS)
    set(_labels ${T_LABELS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${_labels}")
endfunction()

add_subdirectory(support)
foreach(part common sph net render ui mcap integration e2e)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()

# The container images install every Debian package whose libraries the shipped programs link
# (ldd + dpkg -S against docker/Dockerfile.*'s runtime stages): fast, no image build.
if(TARGET fluidcast-server AND TARGET fluidcast-headless)
  find_program(FLUIDCAST_DPKG dpkg)
  find_program(FLUIDCAST_OBJDUMP objdump)
  if(FLUIDCAST_DPKG AND FLUIDCAST_OBJDUMP)
    add_test(NAME Containers.ImagesInstallWhatTheProgramsLoad
             COMMAND python3 "${PROJECT_SOURCE_DIR}/scripts/check-image-packages" --build "${PROJECT_BINARY_DIR}")
    set_tests_properties(Containers.ImagesInstallWhatTheProgramsLoad PROPERTIES LABELS unit)
  endif()
endif()
