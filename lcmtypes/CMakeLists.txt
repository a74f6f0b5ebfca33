file(GLOB MRVS_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
mrvs_lcm_types(TARGET mrvs_lcmtypes FILES ${MRVS_LCM_FILES})
add_library(mrvs::lcmtypes ALIAS mrvs_lcmtypes)
