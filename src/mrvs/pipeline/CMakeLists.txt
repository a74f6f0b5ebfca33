mrvs_add_module(pipeline
  SOURCES camera_link.cc camera_server.cc controller_node.cc frame_stepper.cc lcm_link.cc linear_counterpart.cc
          visual_controller.cc run_figures.cc run_logger.cc scheduling.cc signals.cc threads.cc world_view.cc
  DEPS mrvs::scenario mrvs::control mrvs::arm mrvs::vision mrvs::render mrvs::messaging mrvs::summary mrvs::io
       opencv_core opencv_imgproc)
target_link_libraries(mrvs_pipeline PRIVATE fmt::fmt)
