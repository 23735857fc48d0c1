# libFuzzer targets: only with -DCHANGEMON_FUZZ=ON and clang (see tests/CMakeLists.txt). Not run
# by CI; frame_decoder_fuzz.cpp says how to run it. The code under test is compiled into the
# target itself so that libFuzzer's coverage instrumentation and the sanitizers see it.
set(CHANGEMON_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

add_executable(frame_decoder_fuzz frame_decoder_fuzz.cpp
  ${PROJECT_SOURCE_DIR}/mapping/core/frame_decoder.cpp
  ${PROJECT_SOURCE_DIR}/daemon/lcm/frame_wire_check.cpp
  ${PROJECT_SOURCE_DIR}/daemon/lcm/frame_message.cpp)
target_include_directories(frame_decoder_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
# lcm_types.h silences a GCC-only warning, which clang does not know.
target_compile_options(frame_decoder_fuzz PRIVATE ${CHANGEMON_FUZZ_FLAGS} -g -Wno-unknown-warning-option)
target_link_options(frame_decoder_fuzz PRIVATE ${CHANGEMON_FUZZ_FLAGS})
target_link_libraries(frame_decoder_fuzz PRIVATE Eigen3::Eigen changemon_lcmtypes)

add_executable(frame_decoder_fuzz_seeds make_frame_seeds.cpp
  ${PROJECT_SOURCE_DIR}/daemon/lcm/frame_message.cpp)
target_include_directories(frame_decoder_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(frame_decoder_fuzz_seeds PRIVATE Eigen3::Eigen changemon_lcmtypes)
target_compile_options(frame_decoder_fuzz_seeds PRIVATE -Wno-unknown-warning-option)

# The configuration loader (tests/fuzz/config_loader_fuzz.cpp says how to run it). Every source
# of daemon/config but the command-line glue, which needs ArgParser.
file(GLOB CONFIG_FUZZ_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/daemon/config/*.cpp)
list(FILTER CONFIG_FUZZ_SOURCES EXCLUDE REGEX "config_options\\.cpp$")
add_executable(config_loader_fuzz config_loader_fuzz.cpp ${CONFIG_FUZZ_SOURCES})
target_include_directories(config_loader_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(config_loader_fuzz PRIVATE ${CHANGEMON_FUZZ_FLAGS} -g)
target_link_options(config_loader_fuzz PRIVATE ${CHANGEMON_FUZZ_FLAGS})
target_link_libraries(config_loader_fuzz PRIVATE yaml-cpp)
