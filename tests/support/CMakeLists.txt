# fluidcast::test_support — real child processes and scratch directories for integration tests.
add_library(fluidcast_test_support STATIC child_process.cpp test_certificates.cpp)
add_library(fluidcast::test_support ALIAS fluidcast_test_support)
target_include_directories(fluidcast_test_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(fluidcast_test_support PRIVATE FLUIDCAST_BINARY_DIR="${PROJECT_BINARY_DIR}"
  FLUIDCAST_MAKE_TEST_CERT="${PROJECT_SOURCE_DIR}/scripts/make-test-cert")
target_link_libraries(fluidcast_test_support PUBLIC GTest::gtest PRIVATE fluidcast::warnings)
