# mapping/: frames, geometry, the labelled octree and instances. No LCM or systemd here.
changemon_role_library(changemon_mapping ${CMAKE_CURRENT_SOURCE_DIR}
  Eigen3::Eigen changemon_octomap changemon_opencv yaml-cpp nanoflann::nanoflann)
