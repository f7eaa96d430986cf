# fluidcast::platform — the two ways to get a current GL 4.5 core context: EGL without a window
# (surfaceless / device / pbuffer) and a GLFW window. The renderer never includes these.
add_library(fluidcast_platform STATIC egl_context.cpp glfw_window.cpp)
add_library(fluidcast::platform ALIAS fluidcast_platform)
target_include_directories(fluidcast_platform PUBLIC "${PROJECT_SOURCE_DIR}/client")
target_link_libraries(fluidcast_platform
  PUBLIC glad::glad
  PRIVATE fluidcast::warnings glfw OpenGL::EGL spdlog::spdlog)
