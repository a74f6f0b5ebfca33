# Module render: the OSMesa off-screen renderer of the scene the camera sees.
# libOSMesa is opened at run time (osmesa_library.h), not linked: only its headers are used here.
mrvs_add_module(render
  SOURCES gl_api.cc image_effects.cc osmesa_library.cc plane_texture.cc scene_renderer.cc
  DEPS mrvs::vision mrvs::common opencv_core opencv_imgproc Eigen3::Eigen)
target_include_directories(mrvs_render PRIVATE ${OSMESA_INCLUDE_DIRS})
target_link_libraries(mrvs_render PRIVATE ${CMAKE_DL_LIBS})
target_link_libraries(mrvs_render PRIVATE fmt::fmt)
