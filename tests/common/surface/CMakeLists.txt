fluidcast_test(test_surface
  SOURCES test_marching_cubes_table.cpp test_marching_cubes_topology.cpp test_marching_cubes_accuracy.cpp test_field_function.cpp
    test_active_cells.cpp
  LIBS fluidcast::surface
  LABELS unit surface)
