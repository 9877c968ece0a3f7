# boxwood_geometry: meshes, scenes, triangle tests, procedural meshes.
add_library(boxwood_geometry STATIC procedural.cpp default_scene.cpp)
target_link_libraries(boxwood_geometry PUBLIC boxwood_core)
