# fleet_view_model: what the browser view shows, its JSON frames, and a run directory's replay. No DDS.
add_library(fleet_view_model view_model.cpp run_replay.cpp)
fleet_include_root(fleet_view_model PUBLIC simulator/viewer)
target_link_libraries(fleet_view_model PUBLIC Eigen3::Eigen fleet_trajectory fleet_mission
  PRIVATE nlohmann_json::nlohmann_json fleet_warnings)

if(FLEET_BUILD_DDS)
  # fleet_view: the bridge to the browser, DDS (live_feed) and libwebsockets (web_server) at its edges.
  pkg_check_modules(LIBWEBSOCKETS REQUIRED IMPORTED_TARGET libwebsockets)
  add_executable(fleet_view main.cpp live_feed.cpp web_server.cpp)
  target_link_libraries(fleet_view PRIVATE fleet_view_model fleet_transport fleet_mission CLI11::CLI11
    PkgConfig::LIBWEBSOCKETS fleet_warnings)
endif()

# The page (web/): npm ci into BUILD/npm_view, then esbuild into BUILD/view_page. Not part of
# `all`: it needs the npm registry the first time (scripts/view.sh and scripts/test.sh run it too).
add_custom_target(fleet_view_page
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web/build_page.sh ${CMAKE_BINARY_DIR}
  COMMENT "the view's page: npm ci and esbuild into ${CMAKE_BINARY_DIR}/view_page" VERBATIM)
