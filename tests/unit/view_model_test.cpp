// The browser view's model (simulator/viewer): its frames carry each client what it has not seen,
// once; a run directory's replay feeds it in order, with each replan from its tick on.
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "config/loader/plan_file.hpp"
#include "simulator/viewer/run_replay.hpp"
#include "simulator/viewer/view_model.hpp"

namespace fleet::view {
namespace {

namespace fs = std::filesystem;

planner::Segment Straight(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double T) {
  planner::Segment segment;
  segment.duration = T;
  for (int k = 0; k < 6; ++k) segment.spatial[static_cast<std::size_t>(k)] = from + (to - from) * (k / 5.0);
  segment.timing = {1.0 / T, 1.0 / T, 1.0 / T};
  return segment;
}

nlohmann::json Next(const ViewModel& model, ClientCursor& cursor) { return nlohmann::json::parse(model.Frame(cursor)); }

TEST(view_model, SamplePathEndsAtTheTrajectoryEnd) {
  const planner::Trajectory trajectory({Straight({0, 0, 10}, {10, 0, 10}, 2.0)});
  const std::vector<Eigen::Vector3d> path = SamplePath(trajectory, 0.25);
  ASSERT_EQ(path.size(), 9u);  // 0, 0.25, ..., 1.75, then 2
  EXPECT_NEAR(path.front().x(), 0.0, 1e-9);
  EXPECT_NEAR(path.back().x(), 10.0, 1e-9);
  EXPECT_TRUE(SamplePath(planner::Trajectory{}).empty());
}

TEST(view_model, PlotRowsAreDecimatedAndSentOncePerClient) {
  ViewModel model("live", "m");
  for (int k = 0; k <= 100; ++k) {  // 1 s at 100 Hz, two vehicles
    for (std::uint16_t id : {1, 2}) model.AddGuidance({k * 0.01, id, k * 0.01, 1.0, 1, "following"});
  }
  EXPECT_EQ(model.plot_rows(), 22u);  // 0, 0.1, ..., 1.0 per vehicle
  ClientCursor a, b;
  nlohmann::json first = Next(model, a);
  EXPECT_EQ(first["plot"]["t"].size(), 22u);
  EXPECT_EQ(first["plot"]["from"], 0);
  EXPECT_EQ(Next(model, a)["plot"]["t"].size(), 0u);  // nothing new
  EXPECT_EQ(Next(model, b)["plot"]["t"].size(), 22u);  // another client has its own cursor
  model.AddGuidance({1.1, 1, 1.1, 0.9, 1, "following"});
  nlohmann::json next = Next(model, a);
  ASSERT_EQ(next["plot"]["t"].size(), 1u);
  EXPECT_EQ(next["plot"]["from"], 22);
  EXPECT_DOUBLE_EQ(next["plot"]["gamma_dot"][0].get<double>(), 0.9);
  EXPECT_EQ(next["seq"], 2);
}

TEST(view_model, FramesHoldTheNewestPositionsAndObstacles) {
  ViewModel model("live", "m");
  model.AddState({1.0, 1, {1, 2, 3}, {0, 0, 0}, true});
  model.AddState({2.0, 1, {4, 5, 6}, {1, 0, 0}, true});
  model.AddState({1.5, 1, {9, 9, 9}, {0, 0, 0}, true});  // late: ignored
  model.SetObstacles(2.0, {{2.0, 7, {40, 65.8, 10}, 0.5}});
  ClientCursor cursor;
  nlohmann::json frame = Next(model, cursor);
  EXPECT_EQ(frame["mode"], "live");
  EXPECT_DOUBLE_EQ(frame["t"].get<double>(), 2.0);
  ASSERT_EQ(frame["vehicles"].size(), 1u);
  EXPECT_EQ(frame["vehicles"][0]["p"], nlohmann::json({4.0, 5.0, 6.0}));
  ASSERT_EQ(frame["obstacles"].size(), 1u);
  EXPECT_EQ(frame["obstacles"][0]["id"], 7);
  EXPECT_DOUBLE_EQ(frame["obstacles"][0]["r"].get<double>(), 0.5);
}

TEST(view_model, ReplanKeepsThePreviousPathAndPathsAreSentWhenTheyChange) {
  ViewModel model("live", "m");
  model.SetPath(3, 1, false, {{0, 0, 0}, {1, 0, 0}}, 0.0);
  ClientCursor cursor;
  nlohmann::json frame = Next(model, cursor);
  ASSERT_EQ(frame["paths"].size(), 1u);
  EXPECT_EQ(frame["previous_paths"].size(), 0u);
  EXPECT_FALSE(Next(model, cursor).contains("paths"));  // unchanged: not sent again
  model.SetPath(3, 1, false, {{0, 0, 0}, {1, 0, 0}}, 1.0);  // TRANSIENT_LOCAL repeats it: no change
  EXPECT_FALSE(Next(model, cursor).contains("paths"));
  model.SetPath(3, 1200, true, {{0, 0, 0}, {0.5, 1, 0}, {1, 0, 0}}, 12.0);
  frame = Next(model, cursor);
  ASSERT_EQ(frame["paths"].size(), 1u);
  EXPECT_EQ(frame["paths"][0]["plan_id"], 1200);
  EXPECT_TRUE(frame["paths"][0]["replan"].get<bool>());
  EXPECT_EQ(frame["paths"][0]["points"].size(), 3u);
  ASSERT_EQ(frame["previous_paths"].size(), 1u);
  EXPECT_EQ(frame["previous_paths"][0]["plan_id"], 1);
  model.SetPath(3, 2, false, {{0, 0, 0}}, 13.0);  // a later planner plan does not undo the detour
  EXPECT_FALSE(Next(model, cursor).contains("paths"));
}

TEST(view_model, EventsBeyondTheLimitDropTheOldest) {
  ViewModel model("live", "m");
  for (std::size_t i = 0; i < ViewModel::kMaxEvents + 10; ++i) model.AddEvent({double(i), "sim", "e", std::to_string(i)});
  ClientCursor cursor;
  nlohmann::json frame = Next(model, cursor);
  ASSERT_EQ(frame["events"].size(), ViewModel::kMaxEvents);
  EXPECT_EQ(frame["events"][0]["detail"], "10");
  model.AddEvent({1e3, "vehicle3", "replan", "a \"quoted\" detail"});
  frame = Next(model, cursor);
  ASSERT_EQ(frame["events"].size(), 1u);
  EXPECT_EQ(frame["events"][0]["event"], "replan");
}

TEST(view_replay, CsvLinesAreSplitAsTheRecorderQuotesThem) {
  EXPECT_EQ(SplitCsvLine("1.000,sim,run_start,"), (std::vector<std::string>{"1.000", "sim", "run_start", ""}));
  EXPECT_EQ(SplitCsvLine(R"(2,vehicle3,replan,"d = 1.2, ""ok""")"),
            (std::vector<std::string>{"2", "vehicle3", "replan", "d = 1.2, \"ok\""}));
}

class view_run_directory : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("view_replay_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const char* name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  void WriteRun() {
    Write("states.csv",
          "t,id,px,py,pz,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,ax,ay,az,alive\n"
          "0.000,1,0,0,10,0,0,0,1,0,0,0,0,0,0,0,0,0,1\n"
          "1.000,1,4,0,10,4,0,0,1,0,0,0,0,0,0,0,0,0,1\n"
          "2.000,1,8,0,10,4,0,0,1,0,0,0,0,0,0,0,0,0,1\n");
    Write("guidance.csv",
          "t,id,gamma,gamma_dot,gamma_dot_d,pcx,pcy,pcz,vcx,vcy,vcz,mode,path_error,plan_id,gamma_ddot,neighbours\n"
          "0.000,1,0,1,1,0,0,10,4,0,0,following,0,1,0,\n"
          "1.000,1,1,1,1,4,0,10,4,0,0,following,0,1,0,2;3\n"
          "2.000,1,2,0.98,1,8,0,10,4,0,0,following,0,150,0,\n");
    Write("obstacles.csv", "t,id,px,py,pz,radius,vx,vy,vz\n1.000,1,40,0,10,0.5,0,0,0\n2.000,1,40,0,9,0.5,0,0,-1\n");
    Write("events.csv", "t,source,event,detail\n-1.000,planner,plan_published,\"3 plans, ok\"\n1.500,vehicle1,replan,detour\n");
    mission::FleetPlan plan;
    plan.status = mission::PlanStatus::kFeasible;
    plan.vehicles.push_back({1, {}, {Straight({0, 0, 10}, {40, 0, 10}, 10.0)}, {}});
    plan.vehicles.push_back({2, {}, {Straight({0, 3, 10}, {40, 3, 10}, 10.0)}, {}});
    mission::WritePlan(plan, dir_ / "plan.json");
    // Vehicle 1 replanned at tick 150 (1.5 s at the default control period); vehicle 2 unchanged.
    plan.vehicles[0].segments = {Straight({0, 0, 10}, {40, 2, 10}, 10.0)};
    mission::WritePlan(plan, dir_ / "plan_150.json");
  }
  fs::path dir_;
};

TEST_F(view_run_directory, ReplayFeedsRowsInOrderAndShowsAReplanFromItsTick) {
  WriteRun();
  const RunRecord record = LoadRun(dir_);
  EXPECT_EQ(record.states.size(), 3u);
  EXPECT_EQ(record.paths.size(), 2u);  // plan.json (0) and plan_150.json
  EXPECT_DOUBLE_EQ(record.t_end, 2.0);
  ViewModel model("replay", record.title);
  Replay replay(record, model);
  ClientCursor cursor;
  replay.AdvanceTo(1.2);
  nlohmann::json frame = Next(model, cursor);
  EXPECT_EQ(frame["vehicles"][0]["p"][0], 4.0);
  EXPECT_EQ(frame["plot"]["t"].size(), 2u);
  EXPECT_EQ(frame["paths"][0]["plan_id"], 0);
  EXPECT_EQ(frame["paths"].size(), 2u);
  EXPECT_EQ(frame["obstacles"][0]["p"][2], 10.0);
  EXPECT_EQ(frame["events"].size(), 1u);  // the planner's (t = -1); the replan's comes at 1.5
  EXPECT_FALSE(frame["finished"].get<bool>());
  EXPECT_FALSE(replay.done());
  replay.AdvanceTo(5.0);
  frame = Next(model, cursor);
  EXPECT_EQ(frame["vehicles"][0]["p"][0], 8.0);
  EXPECT_EQ(frame["paths"][0]["plan_id"], 150);
  EXPECT_DOUBLE_EQ(frame["paths"][0]["since"].get<double>(), 1.5);
  EXPECT_EQ(frame["paths"][1]["plan_id"], 0);  // vehicle 2: the same path in plan_150.json
  ASSERT_EQ(frame["previous_paths"].size(), 1u);
  EXPECT_EQ(frame["previous_paths"][0]["plan_id"], 0);
  EXPECT_EQ(frame["obstacles"][0]["p"][2], 9.0);
  EXPECT_EQ(frame["events"][0]["event"], "replan");
  EXPECT_TRUE(frame["finished"].get<bool>());
  EXPECT_TRUE(replay.done());
}

TEST_F(view_run_directory, BadRunDirectoriesAreNamed) {
  try {
    LoadRun(dir_ / "nowhere");
    FAIL() << "no error";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a directory"), std::string::npos) << e.what();
  }
  try {
    LoadRun(dir_);
    FAIL() << "no error";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a run directory: it has no states.csv"), std::string::npos) << e.what();
  }
  WriteRun();
  Write("states.csv", "t,id,px,py,pz,vx,vy,vz,alive\n0.000,1,0,0,10,0,0,0,1\n0.010,1,x,0,10,0,0,0,1\n");
  try {
    LoadRun(dir_);
    FAIL() << "no error";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("states.csv line 3: column px is not a number: 'x'"), std::string::npos)
        << e.what();
  }
  Write("states.csv", "t,id,px\n");
  EXPECT_THROW(LoadRun(dir_), ReplayError);  // columns missing
}

}  // namespace
}  // namespace fleet::view
