# mrvs_lcm_types(TARGET name FILES a.lcm b.lcm ...)
# Runs lcm-gen at build time: C++ headers into <build>/lcmtypes/cpp (an INTERFACE target), and, when
# javac and lcm.jar are present, a jar of the types (<build>/lcmtypes/mrvs_lcmtypes.jar) for lcm-spy.
# Also <pkg>/wire_check.hpp (cmake/lcm_wire_check.py): a bounds check of each type's encoding that runs
# before the generated decode, which trusts the lengths inside a message.
find_program(LCM_GEN_EXECUTABLE lcm-gen REQUIRED)
find_package(Python3 COMPONENTS Interpreter REQUIRED)
find_package(Java COMPONENTS Development QUIET)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java NO_DEFAULT_PATH)

function(mrvs_lcm_types)
  cmake_parse_arguments(ARG "" "TARGET" "FILES" ${ARGN})
  set(cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/cpp)
  set(java_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
  set(headers "")
  set(java_sources "")
  foreach(lcm_file ${ARG_FILES})
    get_filename_component(abs ${lcm_file} ABSOLUTE)
    file(READ ${abs} text)
    string(REGEX MATCH "package[ \t]+([A-Za-z0-9_]+)" _ "${text}")
    set(pkg ${CMAKE_MATCH_1})
    string(REGEX MATCHALL "struct[ \t]+([A-Za-z0-9_]+)" structs "${text}")
    if(NOT pkg)
      message(FATAL_ERROR "${lcm_file}: an LCM type file must declare a package")
    endif()
    set(outs "")
    set(jouts "")
    foreach(s ${structs})
      string(REGEX REPLACE "struct[ \t]+" "" s "${s}")
      list(APPEND outs ${cpp_dir}/${pkg}/${s}.hpp)
      list(APPEND jouts ${java_dir}/${pkg}/${s}.java)
    endforeach()
    add_custom_command(
      OUTPUT ${outs}
      COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-hpath ${cpp_dir} ${abs}
      DEPENDS ${abs}
      COMMENT "lcm-gen (C++) ${lcm_file}" VERBATIM)
    list(APPEND headers ${outs})
    if(Java_JAVAC_EXECUTABLE AND LCM_JAR)
      add_custom_command(
        OUTPUT ${jouts}
        COMMAND ${LCM_GEN_EXECUTABLE} --java --jpath ${java_dir} ${abs}
        DEPENDS ${abs}
        COMMENT "lcm-gen (Java) ${lcm_file}" VERBATIM)
      list(APPEND java_sources ${jouts})
    endif()
  endforeach()
  set(abs_files "")
  foreach(lcm_file ${ARG_FILES})
    get_filename_component(abs ${lcm_file} ABSOLUTE)
    list(APPEND abs_files ${abs})
  endforeach()
  set(wire_script ${PROJECT_SOURCE_DIR}/cmake/lcm_wire_check.py)
  add_custom_command(
    OUTPUT ${cpp_dir}/${pkg}/wire_check.hpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${cpp_dir}/${pkg}
    COMMAND ${Python3_EXECUTABLE} ${wire_script} ${cpp_dir}/${pkg}/wire_check.hpp ${abs_files}
    DEPENDS ${abs_files} ${wire_script}
    COMMENT "wire check of the LCM types" VERBATIM)
  list(APPEND headers ${cpp_dir}/${pkg}/wire_check.hpp)
  add_custom_target(${ARG_TARGET}_gen ALL DEPENDS ${headers})
  add_library(${ARG_TARGET} INTERFACE)
  add_dependencies(${ARG_TARGET} ${ARG_TARGET}_gen)
  target_include_directories(${ARG_TARGET} SYSTEM INTERFACE $<BUILD_INTERFACE:${cpp_dir}>
                                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(DIRECTORY ${cpp_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
  target_link_libraries(${ARG_TARGET} INTERFACE PkgConfig::LCM)
  if(java_sources)
    set(jar ${CMAKE_CURRENT_BINARY_DIR}/${ARG_TARGET}.jar)
    add_custom_command(
      OUTPUT ${jar}
      COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/classes
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/classes
      COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${CMAKE_CURRENT_BINARY_DIR}/classes ${java_sources}
      COMMAND ${Java_JAR_EXECUTABLE} cf ${jar} -C ${CMAKE_CURRENT_BINARY_DIR}/classes .
      DEPENDS ${java_sources}
      COMMENT "javac + jar of the LCM types (for lcm-spy)" VERBATIM)
    add_custom_target(${ARG_TARGET}_jar ALL DEPENDS ${jar})
  endif()
endfunction()
