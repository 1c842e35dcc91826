# The run-report scripts (print_summary.py, plot_run.py) on a hand-made road-search run: no DDS,
# no build products; /usr/bin/python3 with Debian's matplotlib, numpy and yaml.
foreach(part PrintSummaryTest PlotRunTest)
  if(part STREQUAL "PrintSummaryTest")
    set(name scripts_print_summary)
  else()
    set(name scripts_plot_run)
  endif()
  add_test(NAME ${name}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_scripts_test.py --root ${PROJECT_SOURCE_DIR}
            --work ${CMAKE_BINARY_DIR}/scripts_test/${name} ${part})
  set_tests_properties(${name} PROPERTIES TIMEOUT 120 LABELS unit)
endforeach()

# Every executable's command line (idl/transport/process.hpp, ParseCommandLine): --version, --help
# and the documented exit status of a command-line error. Fast: none of them gets as far as DDS.
if(FLEET_BUILD_DDS)
  add_test(NAME cli_exit_codes
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.py --bin ${CMAKE_BINARY_DIR}/bin
            --expect-version ${PROJECT_VERSION})
  set_tests_properties(cli_exit_codes PROPERTIES TIMEOUT 120 LABELS unit)
endif()

# The dependency rules (docs/architecture.md) on the graph the configure step wrote: no cycle,
# the cores DDS-free, every include within the targets linked; each rule also broken on purpose.
add_test(NAME architecture_dependencies
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/architecture_test.py
          --graph ${CMAKE_BINARY_DIR}/architecture/graph.json --root ${PROJECT_SOURCE_DIR} --print)
set_tests_properties(architecture_dependencies PROPERTIES TIMEOUT 60 LABELS unit)

# The launcher behind run_mission.sh (scripts/launch.py), its pure parts: the DDS domain lease, the
# planner-death policy, the process table of a mission, events.csv followed as it grows, and the
# command-line errors with their exit statuses. No DDS, no build products; about two seconds.
add_test(NAME scripts_launcher
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/launcher_test.py --root ${PROJECT_SOURCE_DIR})
set_tests_properties(scripts_launcher PROPERTIES TIMEOUT 60 LABELS unit)
