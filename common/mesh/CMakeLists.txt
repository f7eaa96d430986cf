# fluidcast::mesh — obstacle meshes: OBJ and PLY files to checked, placed triangle meshes, and the
# point-in-mesh test. The shipped meshes (scenes/meshes/) are compiled in.
add_library(fluidcast_mesh STATIC triangle_mesh.cpp)
add_library(fluidcast::mesh ALIAS fluidcast_mesh)
target_include_directories(fluidcast_mesh PUBLIC "${PROJECT_SOURCE_DIR}/common")
target_link_libraries(fluidcast_mesh PUBLIC fluidcast::protocol PRIVATE fluidcast::warnings)
fluidcast_embed(fluidcast_mesh mesh_bunny "${PROJECT_SOURCE_DIR}/scenes/meshes/bunny.obj")
