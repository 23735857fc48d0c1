# daemon/: wires mapping and detection to LCM, persistence and the OS.
# Everything but the two main() files is a library, so tests link the same code the binaries run.
file(GLOB_RECURSE DAEMON_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/config/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lcm/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/service/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/util/*.cpp)
add_library(changemon_daemon STATIC ${DAEMON_LIB_SOURCES})
target_include_directories(changemon_daemon PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(changemon_daemon
  PUBLIC changemon_detection changemon_mapping changemon_lcmtypes spdlog::spdlog yaml-cpp
         PkgConfig::SYSTEMD Threads::Threads
  PRIVATE changemon_warnings)

# Subcommands register themselves (see cli/command.h); they are compiled into the executable
# itself so the linker keeps their registrations.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(changemon ${CLI_SOURCES})
target_link_libraries(changemon PRIVATE changemon_daemon changemon_warnings)

add_executable(changemond ${CMAKE_CURRENT_SOURCE_DIR}/changemond_main.cpp)
target_link_libraries(changemond PRIVATE changemon_daemon changemon_warnings)

install(TARGETS changemon changemond RUNTIME DESTINATION bin)
