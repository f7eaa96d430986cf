# fluidcast::mesher — the client's CPU marching cubes (TriangleSoupBuilder) and its occlusion
# culler, on the shared lattice and tables; no GL, so its tests run with leak detection on.
add_library(fluidcast_mesher STATIC triangle_soup.cpp occlusion.cpp radius_check.cpp)
add_library(fluidcast::mesher ALIAS fluidcast_mesher)
target_include_directories(fluidcast_mesher PUBLIC "${PROJECT_SOURCE_DIR}/client")
target_link_libraries(fluidcast_mesher PUBLIC fluidcast::surface PRIVATE fluidcast::warnings OpenMP::OpenMP_CXX)

# fluidcast::render — metaball texture, field lattice (CPU or compute shaders), active cells, marching-cubes geometry
# shader, Phong shading, camera, box outline; offscreen target and PNG output. No GLFW/EGL here.
add_library(fluidcast_render STATIC
  camera.cpp compute_field.cpp metaball_texture.cpp metaball_renderer.cpp obstacle_meshes.cpp offscreen_target.cpp png_writer.cpp
  screen_space_renderer.cpp synthetic_frame_source.cpp)
add_library(fluidcast::render ALIAS fluidcast_render)
target_include_directories(fluidcast_render PUBLIC "${PROJECT_SOURCE_DIR}/client")
target_link_libraries(fluidcast_render
  PUBLIC fluidcast::gl fluidcast::protocol fluidcast::surface fluidcast::mesher glm::glm
  PRIVATE fluidcast::warnings PNG::PNG spdlog::spdlog OpenMP::OpenMP_CXX)
foreach(shader field_functions marching_cubes marching_cubes_emit marching_cubes.comp
               surface_accelerated.vert surface_accelerated.geom surface_compute.vert
               surface_seed.vert surface_seed.geom surface.frag box.vert box.frag
               field_value.comp field_gradient.comp active_cells.comp active_cells_scan.comp
               screen_space_sphere.vert screen_space_ray screen_space_particles.frag
               screen_space_quad.vert screen_space_smooth.frag screen_space_composite.frag)
  string(REPLACE "." "_" _symbol "shader_${shader}")
  if(shader MATCHES "\\.")
    set(_file "${PROJECT_SOURCE_DIR}/shaders/${shader}")
  else()
    set(_file "${PROJECT_SOURCE_DIR}/shaders/${shader}.glsl")
  endif()
  fluidcast_embed(fluidcast_render ${_symbol} "${_file}")
endforeach()
