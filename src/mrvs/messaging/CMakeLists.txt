mrvs_add_module(messaging
  SOURCES bus.cc channels.cc udpm_receiver.cc
  DEPS mrvs::common mrvs::lcmtypes PkgConfig::LCM)
target_link_libraries(mrvs_messaging PRIVATE fmt::fmt)
