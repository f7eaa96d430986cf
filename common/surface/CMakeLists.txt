# fluidcast::surface — what both sides and the tests share: metaball field functions (shared with
# the GLSL shaders), the field lattice, the generated marching-cubes tables and the CPU reference
# marching cubes. The client's own mesher and occlusion culler live in client/render.
add_library(fluidcast_surface STATIC
  active_cells.cpp field_function.cpp field_lattice.cpp marching_cubes_table.cpp marching_cubes.cpp triangle_mesh.cpp)
add_library(fluidcast::surface ALIAS fluidcast_surface)
target_include_directories(fluidcast_surface PUBLIC "${PROJECT_SOURCE_DIR}/common")
target_link_libraries(fluidcast_surface PRIVATE fluidcast::warnings OpenMP::OpenMP_CXX)
