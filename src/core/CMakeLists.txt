# boxwood_core: vectors, boxes, rays, errors (header-only for now).
add_library(boxwood_core INTERFACE)
target_include_directories(boxwood_core INTERFACE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(boxwood_core INTERFACE boxwood_warnings)
