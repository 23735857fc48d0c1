# detection/: evidence and decisions over the map. No LCM or systemd here.
changemon_role_library(changemon_detection ${CMAKE_CURRENT_SOURCE_DIR} changemon_mapping)
