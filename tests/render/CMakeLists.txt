flue_test(flue_render_tests wall_tiles_test.cc gl_tile_renderer_test.cc gl_ray_caster_test.cc
  INTEGRATION "GlRayCaster.*")
target_link_libraries(flue_render_tests PRIVATE flue_render flue_render_simulator flue_reconstruction)
