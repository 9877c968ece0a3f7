# boxwood_io: scene import (OBJ/MTL, PLY, glTF) and binary ray/hit files.
add_library(boxwood_io STATIC
  import.cpp
  import_obj.cpp
  import_ply.cpp
  import_gltf.cpp
  ray_file.cpp
  atomic_file.cpp
  camera_list.cpp
  image_write.cpp
)
target_include_directories(boxwood_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(boxwood_io PUBLIC boxwood_geometry PRIVATE tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF assimp::assimp nlohmann_json::nlohmann_json)
find_package(OpenEXR REQUIRED)
target_link_libraries(boxwood_io PRIVATE OpenEXR::OpenEXR)
