# bvh_report: the foundation's measurement of every BVH builder x order policy on a scene
# (build ms, SAH cost, Mrays/s on primary and diffuse rays, one thread, medians).
add_executable(bvh_report bvh_report.cpp)
target_link_libraries(bvh_report PRIVATE boxwood_accel boxwood_io nlohmann_json::nlohmann_json)
