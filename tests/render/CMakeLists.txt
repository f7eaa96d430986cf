# The client's CPU mesher and occlusion culler: no GL, leak detection on.
fluidcast_test(test_mesher
  SOURCES test_triangle_soup.cpp test_occlusion.cpp test_radius_check.cpp
  LIBS fluidcast::mesher
  LABELS unit)

# GL tests: a real EGL context on whatever the machine has (Mesa llvmpipe in CI).
fluidcast_test(test_render_gl
  SOURCES test_renderer_gl.cpp test_headless_program.cpp test_screen_space.cpp test_obstacles_gl.cpp
  LIBS fluidcast::render fluidcast::platform fluidcast::surface fluidcast::sph fluidcast::scene PNG::PNG
  LABELS gl)
add_dependencies(test_render_gl fluidcast-headless)
target_compile_definitions(test_render_gl PRIVATE FLUIDCAST_HEADLESS="$<TARGET_FILE:fluidcast-headless>")
# Mesa and LLVM keep some allocations for the process lifetime; lsan.supp names only their
# libraries. Two 56-byte blocks allocated during Mesa's start-up still reach LSan with a stack cut
# at libasan's calloc (the callers have no frame pointers; the slow unwinder takes minutes on
# llvmpipe), which no library suppression can match, so the GL tests run with leak detection off
# (ASan's other checks stay on). test_surface and test_mesher cover the CPU code with leak
# detection on.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${CMAKE_CURRENT_BINARY_DIR}/render_env.cmake")
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/render_env.cmake"
  "foreach(_t IN LISTS test_render_gl_TESTS)\n"
  "  set_tests_properties(\${_t} PROPERTIES ENVIRONMENT \"EGL_PLATFORM=surfaceless;ASAN_OPTIONS=detect_leaks=0:abort_on_error=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp\")\n"
  "endforeach()\n")

# The viewer in a virtual X server: renders 10 synthetic frames, writes a screenshot, exits 0.
find_program(XVFB_RUN xvfb-run)
if(XVFB_RUN)
  set(_shot "${CMAKE_CURRENT_BINARY_DIR}/viewer-screenshot.png")
  add_test(NAME viewer_xvfb_clean COMMAND "${CMAKE_COMMAND}" -E rm -f "${_shot}")
  add_test(NAME viewer_xvfb_screenshot
    COMMAND "${CMAKE_COMMAND}" -E env "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1"
            "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp"
            "${XVFB_RUN}" -a -s "-screen 0 1024x768x24"
            $<TARGET_FILE:fluidcast-viewer> --synthetic 40 --frames 10 --grid 40 --width 320 --height 240
            --screenshot "${_shot}")
  add_test(NAME viewer_xvfb_screenshot_written
    COMMAND "${CMAKE_COMMAND}" -DFILE=${_shot} -P "${CMAKE_CURRENT_SOURCE_DIR}/check_png.cmake")
  set_tests_properties(viewer_xvfb_clean PROPERTIES LABELS gl FIXTURES_SETUP viewer_clean)
  set_tests_properties(viewer_xvfb_screenshot PROPERTIES LABELS gl TIMEOUT 120 FIXTURES_SETUP viewer_shot
                       FIXTURES_REQUIRED viewer_clean)
  set_tests_properties(viewer_xvfb_screenshot_written PROPERTIES LABELS gl FIXTURES_REQUIRED viewer_shot)
endif()
