# The fuzz targets (frame_decoder_fuzz.cpp, config_loader_fuzz.cpp) in two builds:
#  - smoke drivers, with every compiler and in ctest: fuzz_driver_main.cpp runs each target's
#    LLVMFuzzerTestOneInput over its seeds, tests/fuzz/regressions/<target>/ and a fixed number
#    of seeded mutations; the *_asan variants compile the code under test with AddressSanitizer
#    and UndefinedBehaviorSanitizer (CHANGEMON_FUZZ_SANITIZERS, on by default);
#  - libFuzzer targets, with -DCHANGEMON_FUZZ=ON and clang only (coverage-guided; scripts/fuzz.sh
#    builds and runs them for a bounded time, in CI after ctest).
option(CHANGEMON_FUZZ_SANITIZERS "Also build and run the fuzz smoke drivers with ASan+UBSan" ON)

set(FRAME_FUZZ_SOURCES
  ${PROJECT_SOURCE_DIR}/mapping/core/frame_decoder.cpp
  ${PROJECT_SOURCE_DIR}/daemon/lcm/frame_wire_check.cpp
  ${PROJECT_SOURCE_DIR}/daemon/lcm/frame_message.cpp)
# Every source of daemon/config but the command-line glue, which needs ArgParser.
file(GLOB CONFIG_FUZZ_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/daemon/config/*.cpp)
list(FILTER CONFIG_FUZZ_SOURCES EXCLUDE REGEX "config_options\\.cpp$")

# name: frame_decoder or config_loader; runs: mutated inputs per ctest run.
function(changemon_fuzz_smoke name runs)
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set(inputs)
  if(EXISTS ${regressions})
    set(inputs ${regressions})
  endif()
  set(driver ${name}_fuzz.cpp ${name}_seeds.cpp fuzz_driver_main.cpp)

  add_executable(${name}_fuzz_smoke ${driver})
  target_link_libraries(${name}_fuzz_smoke PRIVATE changemon_daemon changemon_warnings)
  target_compile_definitions(${name}_fuzz_smoke PRIVATE CHANGEMON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME fuzz_${name}_smoke
           COMMAND ${name}_fuzz_smoke --runs ${runs} --max-seconds 120
                   --crash-dir ${CMAKE_CURRENT_BINARY_DIR} ${inputs})
  set_tests_properties(fuzz_${name}_smoke PROPERTIES TIMEOUT 300)

  if(CHANGEMON_FUZZ_SANITIZERS)
    # The code under test is compiled into the target so that the sanitizers instrument it.
    set(san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    add_executable(${name}_fuzz_asan ${driver} ${ARGN})
    target_include_directories(${name}_fuzz_asan PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${name}_fuzz_asan PRIVATE CHANGEMON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_compile_options(${name}_fuzz_asan PRIVATE ${san} -g)
    target_link_options(${name}_fuzz_asan PRIVATE ${san})
    target_link_libraries(${name}_fuzz_asan PRIVATE changemon_warnings Eigen3::Eigen
                                                    changemon_lcmtypes yaml-cpp)
    add_test(NAME fuzz_${name}_asan
             COMMAND ${name}_fuzz_asan --runs ${runs} --max-seconds 120
                     --crash-dir ${CMAKE_CURRENT_BINARY_DIR} ${inputs})
    set_tests_properties(fuzz_${name}_asan PROPERTIES TIMEOUT 300 ENVIRONMENT
      "ASAN_OPTIONS=abort_on_error=1:detect_leaks=1;UBSAN_OPTIONS=abort_on_error=1:print_stacktrace=1")
  endif()
endfunction()

changemon_fuzz_smoke(frame_decoder 200000 ${FRAME_FUZZ_SOURCES})
changemon_fuzz_smoke(config_loader 10000 ${CONFIG_FUZZ_SOURCES})

if(NOT CHANGEMON_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "CHANGEMON_FUZZ needs clang (CXX=clang++); no libFuzzer targets")
  return()
endif()

# libFuzzer targets. The code under test is compiled into the target itself so that libFuzzer's
# coverage instrumentation and the sanitizers see it.
set(CHANGEMON_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

add_executable(frame_decoder_fuzz frame_decoder_fuzz.cpp ${FRAME_FUZZ_SOURCES})
target_include_directories(frame_decoder_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
# lcm_types.h silences a GCC-only warning, which clang does not know.
target_compile_options(frame_decoder_fuzz PRIVATE ${CHANGEMON_FUZZ_FLAGS} -g -Wno-unknown-warning-option)
target_link_options(frame_decoder_fuzz PRIVATE ${CHANGEMON_FUZZ_FLAGS})
target_link_libraries(frame_decoder_fuzz PRIVATE Eigen3::Eigen changemon_lcmtypes)

# <target>_fuzz_seeds DIR writes the target's built-in seeds (the smoke driver's) as a corpus.
add_executable(frame_decoder_fuzz_seeds write_seeds_main.cpp frame_decoder_seeds.cpp
  ${PROJECT_SOURCE_DIR}/daemon/lcm/frame_message.cpp)
target_include_directories(frame_decoder_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(frame_decoder_fuzz_seeds PRIVATE Eigen3::Eigen changemon_lcmtypes)
target_compile_options(frame_decoder_fuzz_seeds PRIVATE -Wno-unknown-warning-option)
add_executable(config_loader_fuzz_seeds write_seeds_main.cpp config_loader_seeds.cpp)
target_compile_definitions(config_loader_fuzz_seeds PRIVATE
  CHANGEMON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(config_loader_fuzz config_loader_fuzz.cpp ${CONFIG_FUZZ_SOURCES})
target_include_directories(config_loader_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(config_loader_fuzz PRIVATE ${CHANGEMON_FUZZ_FLAGS} -g)
target_link_options(config_loader_fuzz PRIVATE ${CHANGEMON_FUZZ_FLAGS})
target_link_libraries(config_loader_fuzz PRIVATE yaml-cpp)
