# fluidcast::scene — JSON scene files (docs/scenes.md) to plain structs; the built-in scenes
# from scenes/ are compiled in so programs run from any directory.
add_library(fluidcast_scene STATIC scene.cpp)
add_library(fluidcast::scene ALIAS fluidcast_scene)
target_include_directories(fluidcast_scene PUBLIC "${PROJECT_SOURCE_DIR}/common")
target_link_libraries(fluidcast_scene
  PUBLIC fluidcast::protocol fluidcast::mesh
  PRIVATE fluidcast::warnings nlohmann_json::nlohmann_json)
foreach(builtin dam_break hydrostatic drop seed_box large_dam_break bunny_pour milk_bunny mucus_bunny slime_bunny)
  fluidcast_embed(fluidcast_scene scene_${builtin} "${PROJECT_SOURCE_DIR}/scenes/${builtin}.json")
endforeach()
