# The libFuzzer targets (tests/fuzz/*.cpp), built and registered with ctest (label `fuzz`).
#
# The project builds with g++; libFuzzer and its coverage instrumentation (-fsanitize=fuzzer) are
# clang's. A CMake project has one C++ compiler, so the fuzz targets are a project of their own
# (tests/fuzz/CMakeLists.txt), configured and built by this one as an ExternalProject with
# CMAKE_CXX_COMPILER=clang++: it compiles the code under test again, instrumented, finds yaml-cpp,
# nlohmann-json, Eigen, Fast CDR and Fast DDS as the project does, and takes the DDS types that
# fastddsgen generated in this build. The sub-build runs on every build (BUILD_ALWAYS; a no-op when
# nothing changed) and inherits the build's job limit (make's jobserver).
#
# FLEET_FUZZ (default ON when clang++ can link a libFuzzer target with ASan and UBSan): without
# it, one test `fuzz_unavailable` reports itself skipped (ctest: "Skipped", not a failure).
#
# Tests: fuzz_<target> runs the target for FLEET_FUZZ_SECONDS_<target> seconds (default
# FLEET_FUZZ_SECONDS) from tests/fuzz/corpus/<target>/ (checked in) and a working corpus in the
# build tree (kept between runs); any crash, leak, timeout or UB fails it, and the input is kept
# under build/fuzz/artifacts/. fuzz_<target>_regressions replays every input under
# tests/fuzz/regressions/<target>/ (each a bug found and fixed) once.

include(ExternalProject)

set(FLEET_FUZZ_SECONDS 8 CACHE STRING "seconds each fuzz test runs its target")
set(FLEET_FUZZ_DIR ${PROJECT_SOURCE_DIR}/tests/fuzz)

find_program(FLEET_FUZZ_CLANGXX NAMES clang++ clang++-14 clang++-15 clang++-16)
set(fleet_fuzz_why "")
if(NOT FLEET_FUZZ_CLANGXX)
  set(fleet_fuzz_why "no clang++ (Debian: apt-get install clang libclang-rt-14-dev)")
else()
  # Can it link a libFuzzer target with the sanitizers? (libclang_rt.fuzzer is its own package.)
  set(probe_dir ${CMAKE_BINARY_DIR}/fuzz-probe)
  file(MAKE_DIRECTORY ${probe_dir})
  file(WRITE ${probe_dir}/probe.cpp
       "#include <cstddef>\n#include <cstdint>\n"
       "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${FLEET_FUZZ_CLANGXX} -fsanitize=fuzzer,address,undefined ${probe_dir}/probe.cpp
                          -o ${probe_dir}/probe
                  RESULT_VARIABLE probe_result OUTPUT_VARIABLE probe_output ERROR_VARIABLE probe_output)
  if(NOT probe_result EQUAL 0)
    set(fleet_fuzz_why "${FLEET_FUZZ_CLANGXX} cannot link -fsanitize=fuzzer,address,undefined (Debian: apt-get install libclang-rt-14-dev)")
  endif()
endif()
if(fleet_fuzz_why)
  set(fleet_fuzz_default OFF)
else()
  set(fleet_fuzz_default ON)
endif()
option(FLEET_FUZZ "Build the libFuzzer targets with clang++ and run them in ctest (label fuzz)" ${fleet_fuzz_default})

if(FLEET_FUZZ AND fleet_fuzz_why)
  message(FATAL_ERROR "FLEET_FUZZ=ON but ${fleet_fuzz_why}")
endif()
if(NOT FLEET_FUZZ)
  if(NOT fleet_fuzz_why)
    set(fleet_fuzz_why "FLEET_FUZZ=OFF")
  endif()
  message(STATUS "fuzz targets: not built (${fleet_fuzz_why}); ctest reports fuzz_unavailable skipped")
  add_test(NAME fuzz_unavailable
           COMMAND ${CMAKE_COMMAND} -E echo "fuzz targets not built: ${fleet_fuzz_why}")
  # echo succeeds; the property below turns its exit status into "skipped".
  set_tests_properties(fuzz_unavailable PROPERTIES LABELS fuzz SKIP_RETURN_CODE 0)
  return()
endif()
message(STATUS "fuzz targets: built with ${FLEET_FUZZ_CLANGXX}")

set(fleet_fuzz_targets fuzz_mission fuzz_plan_file)
set(fleet_fuzz_depends)
if(FLEET_BUILD_DDS)
  list(APPEND fleet_fuzz_targets fuzz_sample_trajectory fuzz_sample_tick fuzz_sample_coordination
       fuzz_sample_command fuzz_sample_record fuzz_sample_task)
  set(fleet_fuzz_depends fleet_idl)  # the generated types
  set(fleet_fuzz_dds ON)
else()
  set(fleet_fuzz_dds OFF)
endif()

ExternalProject_Add(fleet_fuzz
  SOURCE_DIR ${FLEET_FUZZ_DIR}
  BINARY_DIR ${CMAKE_BINARY_DIR}/fuzz
  CMAKE_ARGS -DCMAKE_CXX_COMPILER=${FLEET_FUZZ_CLANGXX}
             -DCMAKE_BUILD_TYPE=Fuzz
             -DFLEET_SOURCE_DIR=${PROJECT_SOURCE_DIR}
             -DFLEET_IDL_DIR=${CMAKE_BINARY_DIR}/idl
             -DFLEET_FUZZ_DDS=${fleet_fuzz_dds}
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  DEPENDS ${fleet_fuzz_depends})

# Seconds per target: the parsers get most (their input space is the largest); in all about a
# minute, one target at a time (each is one process on one core).
set(fleet_fuzz_seconds_fuzz_mission 15)
set(fleet_fuzz_seconds_fuzz_plan_file 12)
foreach(target ${fleet_fuzz_targets})
  set(seconds ${FLEET_FUZZ_SECONDS})
  if(DEFINED fleet_fuzz_seconds_${target})
    set(seconds ${fleet_fuzz_seconds_${target}})
  endif()
  set(binary ${CMAKE_BINARY_DIR}/fuzz/bin/${target})
  add_test(NAME ${target}
           COMMAND ${FLEET_FUZZ_DIR}/run_fuzz.sh fuzz ${binary} ${seconds} ${FLEET_FUZZ_DIR}/corpus/${target}
                   ${CMAKE_BINARY_DIR}/fuzz/work/${target})
  add_test(NAME ${target}_regressions
           COMMAND ${FLEET_FUZZ_DIR}/run_fuzz.sh replay ${binary} ${FLEET_FUZZ_DIR}/regressions/${target})
  math(EXPR timeout "${seconds} + 60")
  # Alone (RUN_SERIAL): a fuzzer keeps a core busy for its whole run, and the multiprocess tests
  # beside it measure wall-clock deadlines (realtime overruns, timeouts).
  set_tests_properties(${target} PROPERTIES LABELS fuzz TIMEOUT ${timeout} RUN_SERIAL ON)
  set_tests_properties(${target}_regressions PROPERTIES LABELS fuzz TIMEOUT 120)
endforeach()
