# Multi-process tests: whole missions through scripts/run_mission.sh, each on its own DDS domain
# id (100 + position in the list: 100-132; mp_netns_coordination 140; profiles_test 138) (so ctest -j runs do not see each other), lockstep clock, fixed seeds. The timeout only
# catches hangs. A case leases its domain for all its runs as scripts/launch.py does (a lock per
# domain in /tmp/fleet-domains); when another run on this host holds it (another build's ctest),
# the case flies on the highest free domain instead and says so.
set(FLEET_MP_DOMAIN_BASE 100)
set(FLEET_MP_CASES fly_one fly_three determinism kill_vehicle coord_offset coord_loss_delay coord_switching
  table1 fig5 infeasible inject_faults coord_delayed_start model_mismatch realtime_overrun
  discovery_server shm_profile lockstep_loss fig9 fig10 fig9_loss fig10_hold road_search road_l5
  planner_killed sim_killed launcher_killed late_vehicle late_vehicle_proceed send_period all_lost
  task_refusals task_reproducible)

set(index 0)
foreach(case ${FLEET_MP_CASES})
  math(EXPR domain "${FLEET_MP_DOMAIN_BASE} + ${index}")
  add_test(NAME mp_${case}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mission_case.py ${case}
            --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_BINARY_DIR}/mp_runs --domain ${domain})
  set_tests_properties(mp_${case} PROPERTIES TIMEOUT 400 LABELS multiprocess
    ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")
  math(EXPR index "${index} + 1")
endforeach()
# Process and network faults (the issue's label `fault`): `ctest -L fault`.
foreach(case kill_vehicle lockstep_loss inject_faults planner_killed sim_killed launcher_killed late_vehicle
    late_vehicle_proceed all_lost)
  set_tests_properties(mp_${case} PROPERTIES LABELS "multiprocess;fault")
endforeach()

# 20 vehicles: the Discovery Server chosen by fleet size, a tool joining through it (domain 143).
add_test(NAME mp_large_fleet
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mission_case.py large_fleet
          --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_BINARY_DIR}/mp_runs --domain 143)
set_tests_properties(mp_large_fleet PROPERTIES TIMEOUT 400 LABELS multiprocess
  ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")

# The Debian package (cpack -G DEB): its contents, and the default mission flown from it unpacked
# (domain 139).
add_test(NAME mp_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_case.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/mp_runs/package
          139 ${PROJECT_VERSION})
set_tests_properties(mp_package PROPERTIES TIMEOUT 400 LABELS multiprocess)

# run.mcap read by Foxglove's npm packages (tests/mcap), domain 133; skipped without them.
add_test(NAME mp_mcap
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mcap/mcap_case.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} 133)
set_tests_properties(mp_mcap PROPERTIES TIMEOUT 400 LABELS multiprocess SKIP_RETURN_CODE 77
  ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")

# Real network faults: vehicles in their own network namespaces, nftables dropping packets.
# Skips (exit 77) where namespaces are unavailable.
add_test(NAME mp_netns_coordination
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_coordination.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/mp_runs 140)
set_tests_properties(mp_netns_coordination PROPERTIES TIMEOUT 400 LABELS multiprocess SKIP_RETURN_CODE 77
  ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")

# The avoidance campaign (label `campaign`): 12 seeded encounters, two of each family, each flown
# with avoidance on and off, two at a time on domains 150-151. Fails unless nothing comes within
# d_safe or E with avoidance on, never closer than the control, all arrived in >= 95 %, and the
# controls show the encounters are real. scripts/bench.sh campaign flies 204 on other seeds.
add_test(NAME campaign_small
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/campaign.py --seeds 2 --first-seed 1 --jobs 2
          --domain-base 150 --out ${CMAKE_BINARY_DIR}/campaign_small)
set_tests_properties(campaign_small PROPERTIES TIMEOUT 1200 LABELS "multiprocess;campaign"
  ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")

# The browser view (tests/view): headless Chromium through puppeteer-core watches Fig. 10 fly in
# realtime through fleet_view (live), then its replay; domain 134. Skipped (77) without Node.js,
# Chromium or the npm packages (scripts/test.sh installs them into build/npm_view).
add_test(NAME mp_view
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/view/view_case.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} 134)
set_tests_properties(mp_view PROPERTIES TIMEOUT 400 LABELS multiprocess SKIP_RETURN_CODE 77
  ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")

# Two missions on one DDS domain at once, each byte-identical to alone (run identities), domain 141.
add_test(NAME mp_two_runs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mission_case.py two_runs
          --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_BINARY_DIR}/mp_runs --domain 141)
set_tests_properties(mp_two_runs PROPERTIES TIMEOUT 400 LABELS multiprocess ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")

# The campaign's results do not depend on --jobs, nor on sharing one domain (domains 152-153).
add_test(NAME campaign_jobs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_jobs.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/campaign_jobs 152)
set_tests_properties(campaign_jobs PROPERTIES TIMEOUT 600 LABELS "multiprocess;campaign"
  ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")

# The road search on hosts of their own (run_mission.sh --hosts netns), domain 142; skipped (77)
# without root or network namespaces.
add_test(NAME mp_hosts_netns
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hosts_netns.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/mp_runs 142)
set_tests_properties(mp_hosts_netns PROPERTIES TIMEOUT 400 LABELS "multiprocess;fault" SKIP_RETURN_CODE 77
  ENVIRONMENT "FLEET_BIN=${CMAKE_BINARY_DIR}/bin")
