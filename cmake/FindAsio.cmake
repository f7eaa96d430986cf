# Finds standalone Asio (Debian: libasio-dev), which ships headers only and no CMake config.
# Defines the imported target Asio::asio.
find_path(Asio_INCLUDE_DIR NAMES asio.hpp)
if(Asio_INCLUDE_DIR AND EXISTS "${Asio_INCLUDE_DIR}/asio/version.hpp")
  file(STRINGS "${Asio_INCLUDE_DIR}/asio/version.hpp" _asio_ver REGEX "#define ASIO_VERSION ")
  string(REGEX MATCH "[0-9]+" _asio_num "${_asio_ver}")
  math(EXPR _major "${_asio_num} / 100000")
  math(EXPR _minor "${_asio_num} / 100 % 1000")
  math(EXPR _patch "${_asio_num} % 100")
  set(Asio_VERSION "${_major}.${_minor}.${_patch}")
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Asio REQUIRED_VARS Asio_INCLUDE_DIR VERSION_VAR Asio_VERSION)
if(Asio_FOUND AND NOT TARGET Asio::asio)
  add_library(Asio::asio INTERFACE IMPORTED)
  set_target_properties(Asio::asio PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${Asio_INCLUDE_DIR}"
    # ASIO_HAS_STD_ALIGNED_ALLOC is fixed here because asio/detail/config.hpp derives it from
    # _GLIBCXX_HAVE_ALIGNED_ALLOC, which is only defined once some standard header came first:
    # translation units that include asio first otherwise pick operator new and the others
    # free() for the same inline functions (an ODR violation ASan reports as
    # alloc-dealloc-mismatch; chriskohlhoff/asio#1139).
    INTERFACE_COMPILE_DEFINITIONS "ASIO_STANDALONE;ASIO_NO_DEPRECATED;ASIO_HAS_STD_ALIGNED_ALLOC=1"
    INTERFACE_LINK_LIBRARIES Threads::Threads)
endif()
mark_as_advanced(Asio_INCLUDE_DIR)
