#include "config/loader/plan_file.hpp"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace fleet::mission {
namespace {

using Json = nlohmann::json;

// A straight segment from a to b flown at constant dζ/dt = 1/T, so ζ(T) = 1 exactly.
planner::Segment Straight(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double duration) {
  planner::Segment s;
  s.duration = duration;
  for (std::size_t k = 0; k < 6; ++k) s.spatial[k] = a + (b - a) * (static_cast<double>(k) / 5.0);
  s.timing = {1.0 / duration, 1.0 / duration, 1.0 / duration};
  return s;
}

// Segments with full-precision random values (fixed seed) that still pass Trajectory::Check:
// joined end to start, and θ₂ chosen so that T (θ₀ + θ₁ + θ₂) / 3 = 1 up to rounding.
std::vector<planner::Segment> RandomSegments(std::mt19937& rng, std::size_t count) {
  std::uniform_real_distribution<double> coordinate(-100.0, 100.0);
  std::uniform_real_distribution<double> duration(0.5, 30.0);
  std::vector<planner::Segment> segments(count);
  for (std::size_t s = 0; s < count; ++s) {
    planner::Segment& seg = segments[s];
    seg.duration = duration(rng);
    for (auto& p : seg.spatial) p = Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng));
    if (s > 0) seg.spatial[0] = segments[s - 1].spatial[5];
    std::uniform_real_distribution<double> theta(0.0, 1.0 / seg.duration);
    seg.timing[0] = theta(rng);
    seg.timing[1] = theta(rng);
    seg.timing[2] = 3.0 / seg.duration - seg.timing[0] - seg.timing[1];
  }
  return segments;
}

FleetPlan RandomPlan() {
  std::mt19937 rng(20240611);
  FleetPlan plan;
  plan.status = PlanStatus::kFeasible;
  plan.message = "Ipopt: \"Solve_Succeeded\"\n\tafter 12 iterations, µ = 1e-9";
  plan.solve_time_s = 0.1 + 0.2;  // not representable in few digits
  plan.deconfliction = Deconfliction::kSpatial;
  plan.min_separation = 2.0000000000000004;
  for (std::uint16_t id : {3, 1, 65535}) {
    VehiclePlan v;
    v.id = id;
    v.limits.v_d_max = 6.76 + id * 1e-13;
    v.limits.a_d_max = 4.28 / 3.0;
    v.segments = RandomSegments(rng, id == 1 ? 1 : 3);
    plan.vehicles.push_back(v);
  }
  // Extremes of the number format.
  plan.vehicles[0].segments[0].spatial[1] = Eigen::Vector3d(1e-300, -0.0, 5e-324);
  plan.vehicles[0].segments[0].spatial[2] = Eigen::Vector3d(1.7976931348623157e308, 1e22, 123456789012345680.0);
  return plan;
}

void ExpectSameSegments(const std::vector<planner::Segment>& a, const std::vector<planner::Segment>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t s = 0; s < a.size(); ++s) {
    EXPECT_EQ(a[s].duration, b[s].duration) << "segment " << s;
    for (std::size_t k = 0; k < 6; ++k) {
      for (int c = 0; c < 3; ++c) {
        // Exact: the file must carry every bit.
        EXPECT_EQ(a[s].spatial[k][c], b[s].spatial[k][c]) << "segment " << s << " point " << k << " axis " << c;
        EXPECT_EQ(std::signbit(a[s].spatial[k][c]), std::signbit(b[s].spatial[k][c]));
      }
    }
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(a[s].timing[k], b[s].timing[k]) << "segment " << s;
  }
}

void ExpectSamePlan(const FleetPlan& a, const FleetPlan& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.solve_time_s, b.solve_time_s);
  EXPECT_EQ(a.deconfliction, b.deconfliction);
  EXPECT_EQ(a.min_separation, b.min_separation);
  ASSERT_EQ(a.vehicles.size(), b.vehicles.size());
  for (std::size_t i = 0; i < a.vehicles.size(); ++i) {
    EXPECT_EQ(a.vehicles[i].id, b.vehicles[i].id);
    EXPECT_EQ(a.vehicles[i].limits.v_d_max, b.vehicles[i].limits.v_d_max);
    EXPECT_EQ(a.vehicles[i].limits.a_d_max, b.vehicles[i].limits.a_d_max);
    ExpectSameSegments(a.vehicles[i].segments, b.vehicles[i].segments);
  }
}

TEST(PlanFileTest, StatusNames) {
  EXPECT_EQ(ToString(PlanStatus::kOptimal), "optimal");
  EXPECT_EQ(ToString(PlanStatus::kFeasible), "feasible");
  EXPECT_EQ(ToString(PlanStatus::kInfeasible), "infeasible");
  EXPECT_EQ(ToString(PlanStatus::kError), "error");
}

TEST(PlanFileTest, RoundTripThroughTextIsExact) {
  const FleetPlan plan = RandomPlan();
  for (const VehiclePlan& v : plan.vehicles) ASSERT_FALSE(planner::Trajectory(v.segments).Check().has_value());
  const FleetPlan back = ParsePlan(PlanToJson(plan), "plan.json");
  ExpectSamePlan(plan, back);
  EXPECT_EQ(back.Find(65535), &back.vehicles[2]);
  EXPECT_EQ(back.Find(2), nullptr);
  // A second trip gives the same text.
  EXPECT_EQ(PlanToJson(back), PlanToJson(plan));
}

TEST(PlanFileTest, DetoursRoundTripExactly) {
  // A replan's plan_<n>.json: a detour (C² bump) on one vehicle's segments.
  FleetPlan plan = RandomPlan();
  VehiclePlan& v = plan.vehicles.front();
  const double duration = v.trajectory().duration();
  planner::Detour detour;
  detour.start = 0.25 * duration;
  detour.duration = 0.5 * duration;
  detour.offset = Eigen::Matrix3Xd::Zero(3, 10);
  for (int k = 3; k < 7; ++k) detour.offset.col(k) = Eigen::Vector3d(0.1 * k, -1.0 / 3.0, 2.0 / 7.0);
  v.detours.push_back(detour);
  ASSERT_FALSE(v.trajectory().Check().has_value());
  const FleetPlan back = ParsePlan(PlanToJson(plan), "plan_1.json");
  ASSERT_EQ(back.vehicles.front().detours.size(), 1u);
  const planner::Detour& read = back.vehicles.front().detours.front();
  EXPECT_EQ(read.start, detour.start);
  EXPECT_EQ(read.duration, detour.duration);
  EXPECT_EQ(read.offset, detour.offset);
  EXPECT_TRUE(back.vehicles[1].detours.empty());
  EXPECT_EQ(PlanToJson(back), PlanToJson(plan));
  // A detour that breaks its C² joins is refused with its path.
  v.detours.front().offset.col(0) = Eigen::Vector3d(1.0, 0.0, 0.0);
  try {
    ParsePlan(PlanToJson(plan), "plan_1.json");
    FAIL() << "a detour with a nonzero end control point was accepted";
  } catch (const PlanError& e) {
    EXPECT_NE(std::string(e.what()).find("detour 0: control point 0"), std::string::npos) << e.what();
  }
}

TEST(PlanFileTest, TextHasTheDesignLayout) {
  // Read with a plain JSON parser, independent of ParsePlan.
  const Json j = Json::parse(PlanToJson(RandomPlan()));
  EXPECT_EQ(j.at("format"), "fleet-plan/1");
  EXPECT_EQ(j.at("status"), "feasible");
  EXPECT_EQ(j.at("deconfliction"), "spatial");
  EXPECT_TRUE(j.at("message").is_string());
  EXPECT_TRUE(j.at("solve_time_s").is_number());
  EXPECT_EQ(j.at("min_separation").get<double>(), 2.0000000000000004);
  const Json& v = j.at("vehicles").at(0);
  EXPECT_EQ(v.at("id"), 3);
  EXPECT_TRUE(v.at("id").is_number_integer());
  EXPECT_EQ(v.at("limits").size(), 2u);
  EXPECT_TRUE(v.at("limits").at("v_d_max").is_number());
  EXPECT_TRUE(v.at("limits").at("a_d_max").is_number());
  const Json& seg = v.at("segments").at(1);
  EXPECT_TRUE(seg.at("duration").is_number());
  EXPECT_EQ(seg.at("spatial").size(), 6u);
  EXPECT_EQ(seg.at("spatial").at(5).size(), 3u);
  EXPECT_EQ(seg.at("timing").size(), 3u);
}

TEST(PlanFileTest, EmptyPlanRoundTrips) {
  FleetPlan plan;
  plan.status = PlanStatus::kInfeasible;
  plan.message = "no deconflicted solution";
  const FleetPlan back = ParsePlan(PlanToJson(plan), "plan.json");
  ExpectSamePlan(plan, back);
}

TEST(PlanFileTest, NonFiniteValuesAreNotWritten) {
  FleetPlan plan = RandomPlan();
  plan.vehicles[1].segments[0].timing[2] = std::nan("");
  try {
    PlanToJson(plan);
    FAIL() << "wrote a NaN";
  } catch (const PlanError& e) {
    EXPECT_NE(std::string(e.what()).find("vehicles[1].segments[0].timing[2]"), std::string::npos) << e.what();
  }
}

TEST(PlanFileTest, OptionalHeaderFieldsDefault) {
  const std::string text = R"({"format": "fleet-plan/1", "status": "optimal", "vehicles": []})";
  const FleetPlan plan = ParsePlan(text, "plan.json");
  EXPECT_EQ(plan.status, PlanStatus::kOptimal);
  EXPECT_EQ(plan.message, "");
  EXPECT_EQ(plan.deconfliction, Deconfliction::kTemporal);
  EXPECT_TRUE(plan.vehicles.empty());
}

struct BadPlan {
  const char* name;
  std::function<void(Json&)> edit;
  std::string expected;  // substring after "plan.json: "
};

std::ostream& operator<<(std::ostream& os, const BadPlan& c) { return os << c.name; }

Json& Seg(Json& j, std::size_t v, std::size_t s) { return j["vehicles"][v]["segments"][s]; }

std::vector<BadPlan> BadPlans() {
  return {
      {"FormatWrong", [](Json& j) { j["format"] = "fleet-plan/2"; },
       "format = \"fleet-plan/2\" (expected \"fleet-plan/1\")"},
      {"FormatMissing", [](Json& j) { j.erase("format"); }, "format: missing (required)"},
      {"FormatNotString", [](Json& j) { j["format"] = 1; }, "format = 1 (expected \"fleet-plan/1\")"},
      {"StatusUnknown", [](Json& j) { j["status"] = "good"; },
       "status = \"good\" (must be one of: optimal, feasible, infeasible, error)"},
      {"StatusMissing", [](Json& j) { j.erase("status"); }, "status: missing (required)"},
      {"MessageNotString", [](Json& j) { j["message"] = 3; }, "message: expected a string, got a number"},
      {"SolveTimeNegative", [](Json& j) { j["solve_time_s"] = -1.0; }, "solve_time_s = -1.0 (must be >= 0)"},
      {"DeconflictionUnknown", [](Json& j) { j["deconfliction"] = "both"; },
       "deconfliction = \"both\" (must be one of: temporal, spatial)"},
      {"MinSeparationNull", [](Json& j) { j["min_separation"] = nullptr; },
       "min_separation: expected a number, got null"},
      {"VehiclesMissing", [](Json& j) { j.erase("vehicles"); }, "vehicles: missing (required)"},
      {"VehiclesNotArray", [](Json& j) { j["vehicles"] = Json::object(); },
       "vehicles: expected a list of vehicles, got an object"},
      {"VehicleNotObject", [](Json& j) { j["vehicles"][1] = 5; }, "vehicles[1]: expected an object, got a number"},
      {"IdMissing", [](Json& j) { j["vehicles"][2].erase("id"); }, "vehicles[2].id: missing (required)"},
      {"IdString", [](Json& j) { j["vehicles"][0]["id"] = "3"; }, "vehicles[0].id: expected an integer, got a string"},
      {"IdZero", [](Json& j) { j["vehicles"][0]["id"] = 0; }, "vehicles[0].id = 0 (must be an integer in [1, 65535])"},
      {"IdFraction", [](Json& j) { j["vehicles"][0]["id"] = 2.5; },
       "vehicles[0].id = 2.5 (must be an integer in [1, 65535])"},
      {"IdDuplicate", [](Json& j) { j["vehicles"][1]["id"] = 3; },
       "vehicles[1].id = 3 (must be unique: vehicles[0] has it too)"},
      {"LimitsMissing", [](Json& j) { j["vehicles"][0].erase("limits"); }, "vehicles[0].limits: missing (required)"},
      {"PlanningSpeedNegative", [](Json& j) { j["vehicles"][0]["limits"]["v_d_max"] = -1.0; },
       "vehicles[0].limits.v_d_max = -1.0 (must be > 0)"},
      {"SegmentsNotArray", [](Json& j) { j["vehicles"][0]["segments"] = 1; },
       "vehicles[0].segments: expected a list of segments, got a number"},
      {"NoSegments", [](Json& j) { j["vehicles"][0]["segments"] = Json::array(); }, "vehicles[0].segments: no segments"},
      {"TimingOfTwo", [](Json& j) { Seg(j, 1, 0)["timing"].erase(2); },
       "vehicles[1].segments[0].timing: expected 3 numbers, got 2"},
      {"TimingMissing", [](Json& j) { Seg(j, 0, 2).erase("timing"); },
       "vehicles[0].segments[2].timing: missing (required)"},
      {"SpatialOfFive", [](Json& j) { Seg(j, 0, 0)["spatial"].erase(5); },
       "vehicles[0].segments[0].spatial: expected 6 points, got 5"},
      {"PointOfTwo", [](Json& j) { Seg(j, 2, 1)["spatial"][3].erase(0); },
       "vehicles[2].segments[1].spatial[3]: expected 3 numbers, got 2"},
      {"PointNotArray", [](Json& j) { Seg(j, 0, 1)["spatial"][4] = "x"; },
       "vehicles[0].segments[1].spatial[4]: expected 3 numbers, got a string"},
      {"CoordinateString", [](Json& j) { Seg(j, 0, 1)["spatial"][4][2] = "1"; },
       "vehicles[0].segments[1].spatial[4][2]: expected a number, got a string"},
      {"DurationString", [](Json& j) { Seg(j, 0, 0)["duration"] = "18"; },
       "vehicles[0].segments[0].duration: expected a number, got a string"},
      {"DurationZero", [](Json& j) { Seg(j, 0, 0)["duration"] = 0.0; },
       "vehicles[0].segments[0]: duration 0 (must be finite and > 0)"},
      {"TimingLawShort", [](Json& j) { Seg(j, 0, 1)["timing"][0] = Seg(j, 0, 1)["timing"][0].get<double>() + 0.01; },
       "vehicles[0].segments[1]: timing law reaches zeta"},
      {"TimingNegative", [](Json& j) { Seg(j, 0, 0)["timing"][1] = -0.5; },
       "vehicles[0].segments[0]: timing[1] = -0.5 (must be finite and >= 0)"},
      {"JoinGap", [](Json& j) { Seg(j, 0, 2)["spatial"][0][0] = Seg(j, 0, 2)["spatial"][0][0].get<double>() + 0.5; },
       "vehicles[0].segments: segment 2 starts 0.5"},
      {"RootNotObject", [](Json& j) { j = Json::array(); }, "document: expected an object, got an array"},
  };
}

class BadPlanTest : public ::testing::TestWithParam<BadPlan> {};

TEST_P(BadPlanTest, MessageNamesTheJsonPath) {
  const BadPlan& c = GetParam();
  Json j = Json::parse(PlanToJson(RandomPlan()));
  c.edit(j);
  try {
    ParsePlan(j.dump(), "plan.json");
    FAIL() << "accepted: " << j.dump();
  } catch (const PlanError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("plan.json: " + c.expected), std::string::npos)
        << "message:  " << message << "\nexpected: plan.json: " << c.expected;
  }
}

INSTANTIATE_TEST_SUITE_P(Table, BadPlanTest, ::testing::ValuesIn(BadPlans()),
                         [](const ::testing::TestParamInfo<BadPlan>& info) { return std::string(info.param.name); });

TEST(PlanFileTest, SyntaxErrorsAndHugeNumbersAreReported) {
  try {
    ParsePlan("{\"format\": \"fleet-plan/1\",\n \"status\": }", "plan.json");
    FAIL();
  } catch (const PlanError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("plan.json: JSON syntax error: parse error at line 2, column", 0), 0u)
        << e.what();
  }
  EXPECT_THROW(ParsePlan(R"({"format": "fleet-plan/1", "status": "optimal", "solve_time_s": 1e400})", "plan.json"),
               PlanError);
}

TEST(PlanFileTest, DeeplyNestedValuesAreNamedNotQuoted) {
  // Found by fuzz_plan_file (tests/fuzz/regressions/fuzz_plan_file): the message quoted the
  // value whole, recursing once per level, and 200000 nested arrays overflowed the stack.
  const std::size_t depth = 200000;
  const std::string nested = std::string(depth, '[') + std::string(depth, ']');
  try {
    ParsePlan("{\"format\": " + nested + "}", "plan.json");
    FAIL();
  } catch (const PlanError& e) {
    EXPECT_EQ(std::string(e.what()), "plan.json: format = an array (expected \"fleet-plan/1\")");
  }
  try {
    ParsePlan(R"({"format": "fleet-plan/1", "status": ")" + std::string(1000, 'x') + "\"}", "plan.json");
    FAIL();
  } catch (const PlanError& e) {
    const std::string what = e.what();
    EXPECT_LT(what.size(), 200u) << what;  // a long string is cut short
    EXPECT_NE(what.find("status = \"xxx"), std::string::npos) << what;
  }
}

class PlanFileOnDiskTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("fleet_plan_file_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  std::filesystem::path dir_;
};

TEST_F(PlanFileOnDiskTest, WriteThenReadIsExactAndLeavesNoTemporaryFile) {
  const FleetPlan plan = RandomPlan();
  const auto file = dir_ / "plan.json";
  WritePlan(plan, file);
  FleetPlan other = plan;
  other.message = "replaced";
  WritePlan(other, file);  // overwrites in place
  const FleetPlan back = ReadPlan(file);
  ExpectSamePlan(other, back);
  std::size_t entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
    ++entries;
    EXPECT_EQ(entry.path().filename(), "plan.json");
  }
  EXPECT_EQ(entries, 1u);
}

TEST_F(PlanFileOnDiskTest, ReadErrorsNameTheFile) {
  const auto missing = dir_ / "absent.json";
  try {
    ReadPlan(missing);
    FAIL();
  } catch (const PlanError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(missing.string() + ": cannot open", 0), 0u) << e.what();
  }
  const auto bad = dir_ / "bad.json";
  std::ofstream(bad) << R"({"format": "fleet-plan/1", "status": "optimal", "vehicles": [{"id": 1}]})";
  try {
    ReadPlan(bad);
    FAIL();
  } catch (const PlanError& e) {
    EXPECT_EQ(std::string(e.what()), bad.string() + ": vehicles[0].limits: missing (required)");
  }
}

TEST_F(PlanFileOnDiskTest, WriteIntoAMissingDirectoryFails) {
  EXPECT_THROW(WritePlan(RandomPlan(), dir_ / "no_such_dir" / "plan.json"), PlanError);
}

// --- CheckPlanAgainstMission ----------------------------------------------------------------

constexpr const char* kMission = R"(
vehicles:
  - id: 1
    start: {position: [0, 0, 1]}
    goal: {position: [10, 0, 1]}
    route: [[10, 0, 1], [20, 5, 1]]
  - id: 2
    start: {position: [0, 5, 1]}
    goal: {position: [10, 5, 1]}
)";

// A plan consistent with kMission: vehicle 1 flies 10 s to its goal and 8 s on to the route's
// end; vehicle 2 flies one 18 s segment.
FleetPlan MatchingPlan() {
  FleetPlan plan;
  plan.status = PlanStatus::kOptimal;
  VehiclePlan v1;
  v1.id = 1;
  v1.segments = {Straight({0, 0, 1}, {10, 0, 1}, 10.0), Straight({10, 0, 1}, {20, 5, 1}, 8.0)};
  VehiclePlan v2;
  v2.id = 2;
  v2.segments = {Straight({0, 5, 1}, {10, 5, 1}, 18.0)};
  plan.vehicles = {v1, v2};
  return plan;
}

std::string JoinProblems(const std::vector<std::string>& problems) {
  std::string out;
  for (const auto& p : problems) out += "\n  " + p;
  return out;
}

class CheckPlanTest : public ::testing::Test {
 protected:
  // Exactly one problem, containing `expected`.
  void ExpectOneProblem(const FleetPlan& plan, const std::string& expected) {
    const auto problems = CheckPlanAgainstMission(plan, mission_);
    ASSERT_EQ(problems.size(), 1u) << JoinProblems(problems);
    EXPECT_NE(problems[0].find(expected), std::string::npos) << problems[0] << "\nexpected: " << expected;
  }
  Mission mission_ = ParseMission(kMission, "m.yaml");
};

TEST_F(CheckPlanTest, ConsistentPlanHasNoProblems) {
  EXPECT_TRUE(CheckPlanAgainstMission(MatchingPlan(), mission_).empty())
      << JoinProblems(CheckPlanAgainstMission(MatchingPlan(), mission_));
}

TEST_F(CheckPlanTest, MissingVehicle) {
  FleetPlan plan = MatchingPlan();
  plan.vehicles.erase(plan.vehicles.begin() + 1);
  ExpectOneProblem(plan, "vehicle 2: no plan entry");
}

TEST_F(CheckPlanTest, UnknownVehicle) {
  FleetPlan plan = MatchingPlan();
  plan.vehicles.push_back(plan.vehicles[1]);
  plan.vehicles.back().id = 9;
  ExpectOneProblem(plan, "plan vehicle 9: not in the mission");
}

TEST_F(CheckPlanTest, DuplicateEntry) {
  FleetPlan plan = MatchingPlan();
  plan.vehicles.push_back(plan.vehicles[1]);
  ExpectOneProblem(plan, "vehicle 2: 2 plan entries");
}

TEST_F(CheckPlanTest, WrongStart) {
  FleetPlan plan = MatchingPlan();
  // Shifting the whole vehicle-2 segment keeps it a valid trajectory but leaves its start.
  for (auto& p : plan.vehicles[1].segments[0].spatial) p += Eigen::Vector3d(0, 0, 3);
  const auto problems = CheckPlanAgainstMission(plan, mission_);
  ASSERT_EQ(problems.size(), 2u) << JoinProblems(problems);  // start and goal both missed
  EXPECT_EQ(problems[0], "vehicle 2: first point (0, 5, 4) is 3 m from start.position (0, 5, 1)");
  EXPECT_EQ(problems[1], "vehicle 2: end of segment 0 (10, 5, 4) is 3 m from goal.position (10, 5, 1)");
}

TEST_F(CheckPlanTest, StartWithinToleranceIsAccepted) {
  // kBoundaryTolerance is 1 mm: half of it passes, twice it fails.
  FleetPlan plan = MatchingPlan();
  plan.vehicles[1].segments[0].spatial[0].x() += 0.5 * kBoundaryTolerance;
  EXPECT_TRUE(CheckPlanAgainstMission(plan, mission_).empty());
  plan.vehicles[1].segments[0].spatial[0].x() += 1.5 * kBoundaryTolerance;
  ExpectOneProblem(plan, "vehicle 2: first point");
}

TEST_F(CheckPlanTest, WrongGoal) {
  FleetPlan plan = MatchingPlan();
  plan.vehicles[1].segments[0] = Straight({0, 5, 1}, {11, 5, 1}, 18.0);
  ExpectOneProblem(plan, "vehicle 2: end of segment 0 (11, 5, 1) is 1 m from goal.position (10, 5, 1)");
}

TEST_F(CheckPlanTest, WrongRouteEnd) {
  FleetPlan plan = MatchingPlan();
  plan.vehicles[0].segments[1] = Straight({10, 0, 1}, {20, 7, 1}, 8.0);
  ExpectOneProblem(plan, "vehicle 1: last point (20, 7, 1) is 2 m from the last route point (20, 5, 1)");
}

TEST_F(CheckPlanTest, DurationMismatch) {
  FleetPlan plan = MatchingPlan();
  plan.vehicles[1].segments[0] = Straight({0, 5, 1}, {10, 5, 1}, 18.5);
  ExpectOneProblem(plan, "vehicle 2: total duration 18.5 s differs from vehicle 1's 18 s");
  // Within 1e-6 s is the same duration.
  plan.vehicles[1].segments[0] = Straight({0, 5, 1}, {10, 5, 1}, 18.0 + 1e-7);
  EXPECT_TRUE(CheckPlanAgainstMission(plan, mission_).empty());
}

TEST_F(CheckPlanTest, BadTrajectory) {
  FleetPlan plan = MatchingPlan();
  plan.vehicles[0].segments[1].spatial[0].y() += 0.1;  // a jump at the join
  ExpectOneProblem(plan, "vehicle 1: segment 1 starts");
  plan = MatchingPlan();
  plan.vehicles[1].segments.clear();
  ExpectOneProblem(plan, "vehicle 2: no segments");
}

TEST_F(CheckPlanTest, ReceivedPlanBelongsToTheMission) {
  const FleetPlan plan = MatchingPlan();
  for (const VehiclePlan& v : plan.vehicles) {
    EXPECT_EQ(CheckReceivedPlan(v, mission_), std::nullopt) << *CheckReceivedPlan(v, mission_);
  }
  VehiclePlan unknown = plan.vehicles[1];
  unknown.id = 9;
  EXPECT_EQ(CheckReceivedPlan(unknown, mission_), "vehicle 9: not in the mission");
  VehiclePlan looser = plan.vehicles[1];
  looser.limits.v_d_max = 2.0 * mission_.vehicles[1].limits.v_d_max;  // claims more than the mission allows
  ASSERT_TRUE(CheckReceivedPlan(looser, mission_));
  EXPECT_NE(CheckReceivedPlan(looser, mission_)->find("vehicle 2: limits v_d_max 13.52 m/s"), std::string::npos)
      << *CheckReceivedPlan(looser, mission_);
  VehiclePlan tighter = plan.vehicles[1];
  tighter.limits.a_d_max = 0.5 * mission_.vehicles[1].limits.a_d_max;  // stricter is fine
  EXPECT_EQ(CheckReceivedPlan(tighter, mission_), std::nullopt);
  VehiclePlan elsewhere = plan.vehicles[1];
  for (auto& p : elsewhere.segments[0].spatial) p += Eigen::Vector3d(0, 0, 3);
  EXPECT_EQ(CheckReceivedPlan(elsewhere, mission_),
            "vehicle 2: first point (0, 5, 4) is 3 m from start.position (0, 5, 1)");
  VehiclePlan empty = plan.vehicles[1];
  empty.segments.clear();
  EXPECT_EQ(CheckReceivedPlan(empty, mission_), "vehicle 2: no segments");
}

TEST_F(CheckPlanTest, ReportsEveryProblem) {
  FleetPlan plan = MatchingPlan();
  plan.vehicles[0].id = 5;  // vehicle 1 missing and an unknown 5
  const auto problems = CheckPlanAgainstMission(plan, mission_);
  ASSERT_EQ(problems.size(), 2u) << JoinProblems(problems);
  EXPECT_EQ(problems[0], "plan vehicle 5: not in the mission");
  EXPECT_EQ(problems[1], "vehicle 1: no plan entry");
}

}  // namespace
}  // namespace fleet::mission
