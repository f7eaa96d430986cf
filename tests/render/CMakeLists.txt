# GL tests: a real EGL context on whatever the machine has (Mesa llvmpipe in CI).
fluidcast_test(test_render_gl
  SOURCES test_renderer_gl.cpp test_headless_program.cpp
  LIBS fluidcast::render fluidcast::platform fluidcast::surface PNG::PNG
  LABELS gl)
add_dependencies(test_render_gl fluidcast-headless)
target_compile_definitions(test_render_gl PRIVATE FLUIDCAST_HEADLESS="$<TARGET_FILE:fluidcast-headless>")
# Mesa and LLVM keep some allocations for the process lifetime; suppress only those.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${CMAKE_CURRENT_BINARY_DIR}/render_env.cmake")
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/render_env.cmake"
  "foreach(_t IN LISTS test_render_gl_TESTS)\n"
  "  set_tests_properties(\${_t} PROPERTIES ENVIRONMENT \"EGL_PLATFORM=surfaceless;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp\")\n"
  "endforeach()\n")
