cmake_minimum_required(VERSION 3.25)
project(changemon VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(CHANGEMON_WERROR "Treat warnings as errors (on in CI)" OFF)
option(CHANGEMON_BUILD_TESTS "Build the test suite" ON)
option(CHANGEMON_FUZZ "Build libFuzzer targets (needs clang)" OFF)

# Project-wide warnings; third-party headers are included as SYSTEM so they do not trip -Werror.
add_library(changemon_warnings INTERFACE)
target_compile_options(changemon_warnings INTERFACE -Wall -Wextra)
if(CHANGEMON_WERROR)
  target_compile_options(changemon_warnings INTERFACE -Werror)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(octomap REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nanoflann REQUIRED)
find_package(Threads REQUIRED)

# OctoMap's config exports variables, not a target: wrap it once here.
add_library(changemon_octomap INTERFACE)
target_include_directories(changemon_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(changemon_octomap INTERFACE ${OCTOMAP_LIBRARIES})
add_library(changemon_opencv INTERFACE)
target_include_directories(changemon_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(changemon_opencv INTERFACE ${OpenCV_LIBS})

# One library per role folder, from every .cpp below it (a folder with no sources yet is
# header-only). Public headers are included as "mapping/core/frame.h" etc.
function(changemon_role_library name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARGN} PRIVATE changemon_warnings)
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

configure_file(daemon/version.h.in ${CMAKE_BINARY_DIR}/generated/changemon/version.h @ONLY)

add_subdirectory(lcmtypes)
add_subdirectory(mapping)
add_subdirectory(detection)
add_subdirectory(daemon)

if(CHANGEMON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
