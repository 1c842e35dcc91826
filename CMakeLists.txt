cmake_minimum_required(VERSION 3.20)
project(fleet LANGUAGES CXX VERSION 0.2.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Warnings for the project's own code only (generated IDL code gets its own flags).
set(FLEET_WARNINGS -Wall -Wextra -Wpedantic)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)  # the planner evaluates its rows on the machine's cores (GCC's libgomp)
# FLEET_BUILD_DDS=OFF builds only the DDS-free cores and their unit tests.
option(FLEET_BUILD_DDS "Build the DDS layer, the processes and the multi-process tests" ON)
if(FLEET_BUILD_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
  find_package(OpenSSL REQUIRED)  # the DDS-Security credentials are checked before Fast DDS reads them
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

# fleet_warnings: an interface target every project target links for its flags.
add_library(fleet_warnings INTERFACE)
target_compile_options(fleet_warnings INTERFACE ${FLEET_WARNINGS})

# fleet_include_root(TARGET SCOPE FOLDER...): TARGET's own include root, a directory of the build
# (include_roots/TARGET/) that holds only links to its FOLDERs (repository-relative, and spelt so
# in every #include). A file therefore reaches the headers of the libraries its target links and
# nothing else: an include against the dependency graph does not compile.
function(fleet_include_root target scope)
  set(root ${CMAKE_BINARY_DIR}/include_roots/${target})
  foreach(folder ${ARGN})
    get_filename_component(parent ${root}/${folder} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
    set_property(GLOBAL APPEND PROPERTY FLEET_GRAPH_FOLDERS_${target} ${folder})
  endforeach()
  target_include_directories(${target} ${scope} ${root})
endfunction()

enable_testing()

# The dependency graph, bottom up (docs/architecture.md): planner/trajectory; simulator/core and
# vehicle/core; config/loader; planner/solver and simulator/analysis; idl (DDS types and
# transport); the processes' DDS adapters and executables.
add_subdirectory(config)
if(FLEET_BUILD_DDS)
  add_subdirectory(idl)
endif()
add_subdirectory(planner)
add_subdirectory(simulator)
add_subdirectory(vehicle)
# The dependency graph as the build declares it, for the architecture test
# (tests/unit/scripts/architecture_test.py): each project target, its kind, what it links
# directly and the folders of its include root.
set(fleet_graph "")
foreach(dir config planner simulator vehicle idl)
  if(NOT EXISTS ${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt OR (dir STREQUAL "idl" AND NOT FLEET_BUILD_DDS))
    continue()
  endif()
  get_property(dir_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target ${dir_targets})
    get_target_property(kind ${target} TYPE)
    if(kind STREQUAL "INTERFACE_LIBRARY")
      get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
    else()
      get_target_property(links ${target} LINK_LIBRARIES)
    endif()
    if(NOT links)
      set(links "")
    endif()
    list(REMOVE_ITEM links fleet_warnings)
    get_property(folders GLOBAL PROPERTY FLEET_GRAPH_FOLDERS_${target})
    if(target STREQUAL "fleet_vehicle" OR target STREQUAL "fleet_fault")
      set(folders "")  # a main.cpp only, in its room's top
    endif()
    list(TRANSFORM links PREPEND "\"")
    list(TRANSFORM links APPEND "\"")
    list(JOIN links ", " links_json)
    list(TRANSFORM folders PREPEND "\"")
    list(TRANSFORM folders APPEND "\"")
    list(JOIN folders ", " folders_json)
    if(fleet_graph)
      string(APPEND fleet_graph ",\n")
    endif()
    string(APPEND fleet_graph "    \"${target}\": {\"kind\": \"${kind}\", \"links\": [${links_json}], \"folders\": [${folders_json}]}")
  endforeach()
endforeach()
file(WRITE ${CMAKE_BINARY_DIR}/architecture/graph.json "{\n  \"targets\": {\n${fleet_graph}\n  }\n}\n")

# Install (cmake --install build --prefix /usr) and the Debian package (cd build && cpack -G DEB):
#   PREFIX/bin                the programs, and fleet-run-mission, fleet-task, fleet-inject-fault, fleet-view
#   PREFIX/share/fleet        scripts/, config/ (missions, plans, DDS profiles, security templates), idl/,
#                             ros2/fleet_msgs (the ROS 2 package of the messages), view/ (fleet_view's page,
#                             when it was built: build_page.sh, scripts/test.sh or scripts/view.sh --build)
#   PREFIX/share/doc/fleet    README.md, LICENSE, CHANGELOG.md, docs/
# The scripts find the programs in PREFIX/bin and the processes their DDS profiles in
# PREFIX/share/fleet/config/dds, both relative to where they are: the tree may be moved whole.
include(GNUInstallDirs)
set(FLEET_SHARE_DIR ${CMAKE_INSTALL_DATADIR}/fleet)
if(FLEET_BUILD_DDS)
  install(TARGETS fleet_planner fleet_sim fleet_recorder fleet_vehicle fleet_fault fleet_task fleet_view
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # fleet_view's page as built into the build tree (npm and esbuild are not needed to install it).
  install(DIRECTORY ${CMAKE_BINARY_DIR}/view_page/ DESTINATION ${FLEET_SHARE_DIR}/view OPTIONAL)
  # The ROS 2 package of the fleet's messages, generated from the IDL (idl/CMakeLists.txt).
  install(DIRECTORY ${CMAKE_BINARY_DIR}/ros2/fleet_msgs DESTINATION ${FLEET_SHARE_DIR}/ros2)
endif()
install(PROGRAMS scripts/run_mission.sh scripts/launch.py scripts/netns_hosts.py scripts/link_fault.py
                 scripts/task.sh scripts/inject_fault.sh
                 scripts/make_fleet_pki.sh scripts/plot_run.py scripts/plot_plan.py scripts/print_summary.py
                 scripts/campaign.py scripts/compare_coordination.py scripts/view.sh
        DESTINATION ${FLEET_SHARE_DIR}/scripts)
install(DIRECTORY config/ DESTINATION ${FLEET_SHARE_DIR}/config
        FILES_MATCHING PATTERN "*.yaml" PATTERN "*.json" PATTERN "*.xml"
        PATTERN "loader" EXCLUDE PATTERN "parameters" EXCLUDE)
install(DIRECTORY idl/fleet/ DESTINATION ${FLEET_SHARE_DIR}/idl FILES_MATCHING PATTERN "*.idl")
install(FILES README.md LICENSE CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
# The entry points on PATH: each runs its script in PREFIX/share/fleet/scripts.
foreach(entry "fleet-run-mission:run_mission.sh" "fleet-task:task.sh" "fleet-inject-fault:inject_fault.sh"
              "fleet-view:view.sh")
  string(REPLACE ":" ";" entry "${entry}")
  list(GET entry 0 command)
  list(GET entry 1 script)
  file(WRITE ${CMAKE_BINARY_DIR}/entry_points/${command}
       "#!/bin/sh\n# ${command}: ${script} of the installed fleet (PREFIX/share/fleet/scripts).\n"
       "exec \"$(dirname \"$(readlink -f \"$0\")\")/../${FLEET_SHARE_DIR}/scripts/${script}\" \"$@\"\n")
  install(PROGRAMS ${CMAKE_BINARY_DIR}/entry_points/${command} DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fleet)
set(CPACK_PACKAGE_VENDOR "fleet developers")
set(CPACK_PACKAGE_CONTACT "fleet developers <fleet-dev@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "flight stack for cooperative, time-critical missions of multirotor teams over Fast DDS")
set(CPACK_PACKAGE_DESCRIPTION "Cooperative trajectory generation (PH Bezier paths, Ipopt), time coordination \
over a lossy network, collision avoidance, tasks in flight and a 6DOF multirotor simulator, each process \
talking over DDS (Fast DDS 2.9).")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # the shared libraries' packages (Fast DDS, Ipopt, ...), by dpkg-shlibdeps
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-yaml, python3-matplotlib, python3-numpy, openssl")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)

option(FLEET_BUILD_TESTS "Build the unit tests, multi-process tests and benchmarks" ON)
if(FLEET_BUILD_TESTS)
  add_subdirectory(tests)
endif()
