mrvs_add_module(messaging
  SOURCES bus.cc channels.cc log_recorder.cc udpm_receiver.cc
  DEPS mrvs::common mrvs::lcmtypes PkgConfig::LCM Threads::Threads)
target_link_libraries(mrvs_messaging PRIVATE fmt::fmt)
