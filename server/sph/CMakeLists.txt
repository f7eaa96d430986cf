# fluidcast::sph — the SPH simulation core: a pure library (no sockets, no logging, no I/O).
add_library(fluidcast_sph STATIC
  boundary_particles.cpp brute_force_search.cpp column_at_rest.cpp dam_break_front.cpp dfsph_step.cpp fluid_parameters.cpp mesh_sampling.cpp
  forces/adhesion.cpp forces/implicit_viscosity.cpp forces/non_pressure_forces.cpp forces/surface_tension.cpp
  forces/viscosity.cpp forces/xsph.cpp
  neighbour_grid.cpp neighbour_pairs.cpp
  particle_set.cpp simd_dispatch.cpp solver.cpp thread_tuner.cpp wcsph_step.cpp)
add_library(fluidcast::sph ALIAS fluidcast_sph)
target_include_directories(fluidcast_sph PUBLIC "${PROJECT_SOURCE_DIR}/server")
target_link_libraries(fluidcast_sph
  PUBLIC fluidcast::scene fluidcast::protocol OpenMP::OpenMP_CXX
  PRIVATE fluidcast::warnings)
