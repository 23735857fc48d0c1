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

# --- install and package ---------------------------------------------------------------------
include(GNUInstallDirs)
install(FILES config/changemond.yaml DESTINATION /etc/changemon)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The unit names /usr/bin/changemond; point it at the binary where this prefix installs it.
file(READ systemd/changemond.service CHANGEMON_UNIT)
string(REPLACE "/usr/bin/changemond" "${CMAKE_INSTALL_FULL_BINDIR}/changemond" CHANGEMON_UNIT
               "${CHANGEMON_UNIT}")
file(WRITE ${CMAKE_BINARY_DIR}/systemd/changemond.service "${CHANGEMON_UNIT}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS systemd/changemond.service)
install(FILES ${CMAKE_BINARY_DIR}/systemd/changemond.service DESTINATION /lib/systemd/system)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME changemon)
set(CPACK_PACKAGE_CONTACT "changemon developers <changemon@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Change-monitoring daemon for indoor scanning rigs")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "liboctomap1.9, liblcm1, libopencv-core406, libopencv-imgcodecs406, libopencv-imgproc406, libspdlog1.10, libfmt9, libyaml-cpp0.7, libsystemd0, libglib2.0-0")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "liblcm-bin")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
include(CPack)
