# cmake -DFILE=path -P check_png.cmake: fails unless FILE is a PNG of more than 1 KiB.
if(NOT EXISTS "${FILE}")
  message(FATAL_ERROR "${FILE}: not written")
endif()
file(SIZE "${FILE}" _size)
file(READ "${FILE}" _magic LIMIT 8 HEX)
if(_size LESS 1024 OR NOT _magic STREQUAL "89504e470d0a1a0a")
  message(FATAL_ERROR "${FILE}: not a plausible PNG (${_size} bytes, magic ${_magic})")
endif()
