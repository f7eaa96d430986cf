# Generates a GLAD 2 loader (gl core 4.5 and EGL 1.5, with the internal loader) with Debian's
# `glad` generator into the build tree at configure time. --reproducible uses the specification
# the package ships, so the output is the same on every machine; it is never committed.
# Defines the target glad::glad.
find_program(GLAD_EXECUTABLE NAMES glad)
set(_glad_dir "${CMAKE_BINARY_DIR}/glad")
set(_glad_exts
  GL_KHR_debug
  EGL_EXT_platform_base EGL_MESA_platform_surfaceless EGL_KHR_surfaceless_context
  EGL_EXT_device_base EGL_EXT_device_enumeration EGL_EXT_device_query EGL_EXT_platform_device)
list(JOIN _glad_exts "," _glad_ext_list)
set(_glad_args --quiet --reproducible --api "gl:core=4.5,egl=1.5" --extensions "${_glad_ext_list}"
    --out-path "${_glad_dir}" c --loader)
string(SHA1 _glad_key "${_glad_args}")
set(_glad_stamp "${_glad_dir}/.stamp-${_glad_key}")
if(GLAD_EXECUTABLE AND NOT EXISTS "${_glad_stamp}")
  file(REMOVE_RECURSE "${_glad_dir}")
  execute_process(COMMAND "${GLAD_EXECUTABLE}" ${_glad_args}
    RESULT_VARIABLE _glad_result OUTPUT_QUIET ERROR_VARIABLE _glad_err)
  if(NOT _glad_result EQUAL 0)
    message(FATAL_ERROR "glad generation failed (${_glad_result}):\n${_glad_err}")
  endif()
  file(TOUCH "${_glad_stamp}")
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Glad REQUIRED_VARS GLAD_EXECUTABLE)
if(Glad_FOUND AND NOT TARGET glad::glad)
  add_library(fluidcast_glad STATIC "${_glad_dir}/src/gl.c" "${_glad_dir}/src/egl.c")
  target_include_directories(fluidcast_glad SYSTEM PUBLIC "${_glad_dir}/include")
  target_link_libraries(fluidcast_glad PUBLIC ${CMAKE_DL_LIBS})
  set_target_properties(fluidcast_glad PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_library(glad::glad ALIAS fluidcast_glad)
endif()
