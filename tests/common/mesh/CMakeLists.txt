fluidcast_test(test_mesh SOURCES test_triangle_mesh.cpp LIBS fluidcast::mesh fluidcast::test_support)
