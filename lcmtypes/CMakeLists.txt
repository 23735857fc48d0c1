# The .lcm files are the interface; C++ headers are generated into the build tree at build time.
file(GLOB CHANGEMON_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(LCM_GEN_DIR ${CMAKE_BINARY_DIR}/generated/lcmtypes)
set(LCM_GEN_HEADERS)
foreach(lcm_file ${CHANGEMON_LCM_FILES})
  get_filename_component(type_name ${lcm_file} NAME_WE)
  list(APPEND LCM_GEN_HEADERS ${LCM_GEN_DIR}/changemon/${type_name}.hpp)
endforeach()
find_program(LCM_GEN lcm-gen REQUIRED)
add_custom_command(
  OUTPUT ${LCM_GEN_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LCM_GEN_DIR}
  COMMAND ${LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${LCM_GEN_DIR} ${CHANGEMON_LCM_FILES}
  DEPENDS ${CHANGEMON_LCM_FILES}
  COMMENT "Generating C++ LCM types"
  VERBATIM)
add_custom_target(changemon_lcmtypes_gen DEPENDS ${LCM_GEN_HEADERS})

add_library(changemon_lcmtypes INTERFACE)
add_dependencies(changemon_lcmtypes changemon_lcmtypes_gen)
target_include_directories(changemon_lcmtypes SYSTEM INTERFACE ${LCM_GEN_DIR})
target_link_libraries(changemon_lcmtypes INTERFACE PkgConfig::LCM)
