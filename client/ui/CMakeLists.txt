# fluidcast::ui_model — what the viewer's status and controls show and do (no window, no GL), so
# that tests drive it directly; fluidcast::overlay — the Dear ImGui layer that draws it
# (Debian's libimgui-dev: a static library with the GLFW and OpenGL 3 backends, found with pkg-config).
add_library(fluidcast_ui_model STATIC viewer_model.cpp)
add_library(fluidcast::ui_model ALIAS fluidcast_ui_model)
target_include_directories(fluidcast_ui_model PUBLIC "${PROJECT_SOURCE_DIR}/client")
target_link_libraries(fluidcast_ui_model PUBLIC fluidcast::protocol PRIVATE fmt::fmt fluidcast::warnings)

find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
# The static library's GLFW backend and GL loader need GLFW and libdl after it on the link line.
# (A plain -lglfw: CMake would fold the glfw target into its first place, before the archive.)
target_link_libraries(PkgConfig::IMGUI INTERFACE -lglfw ${CMAKE_DL_LIBS})
add_library(fluidcast_overlay STATIC overlay.cpp)
add_library(fluidcast::overlay ALIAS fluidcast_overlay)
target_link_libraries(fluidcast_overlay
  PUBLIC fluidcast::ui_model
  PRIVATE PkgConfig::IMGUI fmt::fmt fluidcast::warnings)
