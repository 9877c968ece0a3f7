# boxwood_render: cameras, samplers, integrators, film and the tiled renderer. It reaches
# geometry only through the Accel interface (boxwood_accel); images go out through boxwood_io.
add_library(boxwood_render STATIC
  camera/camera.cpp
  sampler/sampler.cpp
  integrator/material.cpp
  integrator/integrators.cpp
  film/film.cpp
  render_scene.cpp
  renderer.cpp
  analysis/convergence.cpp
)
target_include_directories(boxwood_render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(boxwood_render PUBLIC boxwood_accel boxwood_io TBB::tbb PRIVATE boxwood_warnings)
