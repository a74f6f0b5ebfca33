# Module render: the OSMesa off-screen renderer of the scene the camera sees.
mrvs_add_module(render
  SOURCES gl_api.cc image_effects.cc plane_texture.cc scene_renderer.cc
  DEPS mrvs::vision mrvs::common PkgConfig::OSMESA opencv_core opencv_imgproc Eigen3::Eigen)
target_link_libraries(mrvs_render PRIVATE fmt::fmt)
