# common/: what server and client must agree on. One target per folder.
foreach(part protocol app transport mesh scene surface mcap)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
  endif()
endforeach()
