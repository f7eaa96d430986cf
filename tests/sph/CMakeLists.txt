fluidcast_test(test_sph_kernels SOURCES test_kernels.cpp LIBS fluidcast::sph)
fluidcast_test(test_sph_neighbours SOURCES test_neighbour_search.cpp LIBS fluidcast::sph)
fluidcast_test(test_sph_solver SOURCES test_solver.cpp test_hard_cases.cpp test_wcsph_forces.cpp LIBS fluidcast::sph)
fluidcast_test(test_sph_accuracy SOURCES test_accuracy.cpp LIBS fluidcast::sph LABELS accuracy)
