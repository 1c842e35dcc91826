// The onboard stack as fleet_vehicle runs it, without DDS: a plan received, ticks in, commands
// and events out; a static obstacle on the path detoured at the tick the job states, through
// the injected executor; the executor's failures and a plan that overtakes a detour refused
// with a reason, the vehicle flying on.

#include "vehicle/core/onboard_stack.hpp"

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/unit/vehicle/avoidance_scenes.hpp"

namespace fleet::vehicle {
namespace {

constexpr double kDt = 0.01;
constexpr std::uint16_t kOwnId = 1;

struct RecordingSink final : OnboardSink {
  struct Row {
    double t;
    std::string event;
    std::string detail;
  };
  std::vector<Row> events;
  std::vector<std::string> logs;
  std::vector<std::string> rejected_tracks;
  std::vector<std::uint64_t> replanned_at;

  void Event(double t, const std::string& event, const std::string& detail) override {
    events.push_back({t, event, detail});
  }
  void Log(LogLevel, const std::string& message) override { logs.push_back(message); }
  void TrackRejected(const std::string& why) override { rejected_tracks.push_back(why); }
  void Replanned(std::uint64_t tick, const planner::Trajectory& flown) override {
    replanned_at.push_back(tick);
    EXPECT_FALSE(flown.detours().empty());
  }
  const Row* Find(const std::string& event) const {
    for (const Row& r : events) {
      if (r.event == event) return &r;
    }
    return nullptr;
  }
};

/// Counts the jobs it runs (inline), or refuses to start any.
class CountingExecutor final : public DetourExecutor {
 public:
  explicit CountingExecutor(bool refuse, int* submitted) : refuse_(refuse), submitted_(submitted) {}
  std::future<DetourPlan> Submit(ReplanJob job) override {
    ++*submitted_;
    if (refuse_) throw std::runtime_error("no thread");
    return InlineDetourExecutor().Submit(std::move(job));
  }

 private:
  bool refuse_;
  int* submitted_;
};

OnboardParams Params(bool obstacles) {
  OnboardParams p;
  p.id = kOwnId;
  p.guidance.dt_ctrl = kDt;
  p.avoidance.dt_ctrl = kDt;
  p.avoidance.collision.detection_range = 40.0;
  p.avoidance.detour.max_position = 2.5;
  p.avoidance.detour.E_d = 4.0;
  p.hold_point = Eigen::Vector3d(0, 0, 2);
  p.avoid_obstacles = obstacles;
  return p;
}

/// Flies the stack on a perfect vehicle (the measured state is the last target) for `seconds`,
/// a static obstacle of radius 0.5 at `obstacle` sensed every tick when given.
struct Flight {
  RecordingSink sink;
  int submitted = 0;
  OnboardStack stack;
  VehicleState state;
  std::uint64_t tick = 0;
  double least_clearance = 1e9;

  Flight(bool obstacles, std::unique_ptr<DetourExecutor> executor)
      : stack(Params(obstacles), std::move(executor), sink) {
    state.p_W = Eigen::Vector3d(0, 0, 2);
  }

  void Run(double seconds, const std::optional<Eigen::Vector3d>& obstacle,
           const std::function<void(std::uint64_t)>& each_tick = {}) {
    const std::uint64_t end = tick + static_cast<std::uint64_t>(seconds / kDt + 0.5);
    for (; tick < end; ++tick) {
      if (each_tick) each_tick(tick);
      const double t = static_cast<double>(tick) * kDt;
      std::vector<ObstacleTrack> tracks;
      if (obstacle) tracks.push_back(ObstacleTrack{7, t, *obstacle, Eigen::Vector3d::Zero(), 0.5});
      OnboardInput in;
      in.tick = tick;
      in.t = t;
      in.mission_start = 0.0;
      in.lockstep = true;
      in.state = &state;
      in.tracks = &tracks;
      stack.BeginTick(t, 0.0);
      const GuidanceOutput out = stack.Step(in);
      state.p_W = out.target.p_W;
      state.v_W = out.target.v_W;
      if (obstacle) least_clearance = std::min(least_clearance, (state.p_W - *obstacle).norm() - 0.5);
    }
  }
};

TEST(OnboardStackTest, FliesTheNewestPlanItReceives) {
  Flight f(false, std::make_unique<InlineDetourExecutor>());
  EXPECT_FALSE(f.stack.PrepareBeforeStart());
  f.stack.ReceivePlan(test::StraightTrajectory(), 2);
  f.stack.ReceivePlan(test::StraightTrajectory(), 1);  // older than the one filed: ignored
  EXPECT_TRUE(f.stack.PrepareBeforeStart());
  EXPECT_EQ(f.stack.plan_id(), 2u);
  ASSERT_NE(f.sink.Find("trajectory_received"), nullptr);
  f.Run(5.0, std::nullopt);
  EXPECT_NEAR(f.state.p_W.x(), 25.0, 0.5);  // 5 m/s on schedule
  EXPECT_EQ(f.sink.Find("replan"), nullptr);
}

TEST(OnboardStackTest, DetoursAStaticObstacleAtTheTickItsJobStates) {
  int submitted = 0;
  Flight f(true, std::make_unique<CountingExecutor>(false, &submitted));
  f.stack.ReceivePlan(test::StraightTrajectory(), 1);
  ASSERT_TRUE(f.stack.PrepareBeforeStart());
  f.Run(15.0, Eigen::Vector3d(50, 0, 2));
  ASSERT_EQ(f.sink.replanned_at.size(), 1u);
  EXPECT_EQ(submitted, 1);
  const RecordingSink::Row* replan = f.sink.Find("replan");
  ASSERT_NE(replan, nullptr);
  EXPECT_NE(replan->detail.find("applied at tick " + std::to_string(f.sink.replanned_at[0])), std::string::npos);
  EXPECT_EQ(f.stack.replans(), 1u);
  // The vehicle really went round it: d_safe = 1 m from the surface, with the ideal follower.
  EXPECT_GT(f.least_clearance, 1.0);
  // Control: the same flight with avoidance off goes through the obstacle.
  Flight control(false, std::make_unique<InlineDetourExecutor>());
  control.stack.ReceivePlan(test::StraightTrajectory(), 1);
  control.stack.PrepareBeforeStart();
  control.Run(15.0, Eigen::Vector3d(50, 0, 2));
  EXPECT_LT(control.least_clearance, 0.0);
}

TEST(OnboardStackTest, AJobThatCannotStartIsRefusedAndTheVehicleFliesOn) {
  int submitted = 0;
  Flight f(true, std::make_unique<CountingExecutor>(true, &submitted));
  f.stack.ReceivePlan(test::StraightTrajectory(), 1);
  f.stack.PrepareBeforeStart();
  f.Run(12.0, Eigen::Vector3d(50, 0, 2));
  EXPECT_GE(submitted, 1);
  EXPECT_TRUE(f.sink.replanned_at.empty());
  bool named = false;
  for (const auto& e : f.sink.events) named = named || e.detail.find("cannot start the detour job: no thread") != std::string::npos;
  EXPECT_TRUE(named);
  // The last-resort layer then stops the fleet short of the obstacle rather than flying into it.
  EXPECT_NE(f.sink.Find("avoidance_stop"), nullptr);
  EXPECT_GT(f.least_clearance, 1.0);
}

TEST(OnboardStackTest, APlanArrivingWhileADetourIsPendingDropsTheDetour) {
  Flight f(true, std::make_unique<InlineDetourExecutor>());
  f.stack.ReceivePlan(test::StraightTrajectory(), 1);
  f.stack.PrepareBeforeStart();
  bool sent = false;
  // A new plan (id 2) the tick after the first job was submitted: the job's detour, computed on
  // plan 1, must not be applied on plan 2.
  f.Run(15.0, Eigen::Vector3d(50, 0, 2), [&](std::uint64_t) {
    if (!sent && f.sink.Find("avoidance_started") != nullptr) {
      f.stack.ReceivePlan(test::StraightTrajectory(), 2);
      sent = true;
    }
  });
  ASSERT_TRUE(sent);
  bool dropped = false;
  for (const auto& e : f.sink.events) dropped = dropped || e.detail.find("a new plan arrived") != std::string::npos;
  EXPECT_TRUE(dropped);
  EXPECT_EQ(f.stack.plan_id(), 2u);
}

TEST(OnboardStackTest, TracksFromTheFutureAreRefusedWithTheReason) {
  Flight f(true, std::make_unique<InlineDetourExecutor>());
  f.stack.ReceivePlan(test::StraightTrajectory(), 1);
  f.stack.PrepareBeforeStart();
  std::vector<ObstacleTrack> tracks{ObstacleTrack{3, 99.0, Eigen::Vector3d(10, 0, 2), Eigen::Vector3d::Zero(), 0.5}};
  OnboardInput in;
  in.t = 1.0;
  in.tick = 100;
  in.state = &f.state;
  in.tracks = &tracks;
  f.stack.BeginTick(1.0, 0.0);
  f.stack.Step(in);
  ASSERT_EQ(f.sink.rejected_tracks.size(), 1u);
  EXPECT_NE(f.sink.rejected_tracks[0].find("obstacle 3"), std::string::npos);
  EXPECT_EQ(f.stack.avoiding(), 0);
}

// Tasks from the ground station (task_leg.hpp): planned at the tick they name, applied
// tasks.lead later, answered through the sink; refused with the reason, nothing changed.
Task InspectTask(std::uint32_t id, double at, const Eigen::Vector3d& point) {
  Task task;
  task.id = id;
  task.vehicle = kOwnId;
  task.kind = TaskKind::kInspect;
  task.apply_at = at;
  task.point = point;
  task.radius = 0.3;
  return task;
}

const RecordingSink::Row* FindWith(const RecordingSink& sink, const std::string& event, const std::string& words) {
  for (const auto& r : sink.events) {
    if (r.event == event && r.detail.find(words) != std::string::npos) return &r;
  }
  return nullptr;
}

TEST(OnboardStackTest, ATaskIsPlannedAtItsTickAndItsLegFlown) {
  const Eigen::Vector3d point(60, 3, 2);
  Flight f(false, std::make_unique<InlineDetourExecutor>());
  f.stack.ReceivePlan(test::StraightTrajectory(), 1);
  f.stack.PrepareBeforeStart();
  f.stack.ReceiveTask(InspectTask(5, 2.0, point));
  double closest = 1e9;
  f.Run(20.0, std::nullopt, [&](std::uint64_t) { closest = std::min(closest, (f.state.p_W - point).norm()); });
  const RecordingSink::Row* accepted = f.sink.Find("task_accepted");
  ASSERT_NE(accepted, nullptr) << (f.sink.Find("task_refused") ? f.sink.Find("task_refused")->detail : "");
  // Planned at the tick of t = 2 s, applied tasks.lead = 0.2 s later.
  EXPECT_NEAR(accepted->t, 2.2, 1e-9);
  EXPECT_NE(accepted->detail.find("task 5: inspect leg applied at tick 220"), std::string::npos) << accepted->detail;
  ASSERT_EQ(f.sink.replanned_at, std::vector<std::uint64_t>{220});
  EXPECT_LE(closest, 0.3);
  EXPECT_NE(f.sink.Find("task_done"), nullptr);
  EXPECT_EQ(f.stack.task_in_progress(), 0u);
  // Control: without the task the vehicle does not go there.
  Flight control(false, std::make_unique<InlineDetourExecutor>());
  control.stack.ReceivePlan(test::StraightTrajectory(), 1);
  control.stack.PrepareBeforeStart();
  double control_closest = 1e9;
  control.Run(20.0, std::nullopt, [&](std::uint64_t) { control_closest = std::min(control_closest, (control.state.p_W - point).norm()); });
  EXPECT_GT(control_closest, 2.5);
}

TEST(OnboardStackTest, TasksItCannotTakeAreRefusedWithTheReason) {
  Flight f(false, std::make_unique<InlineDetourExecutor>());
  f.stack.ReceivePlan(test::StraightTrajectory(), 1);
  f.stack.PrepareBeforeStart();
  f.stack.ReceiveTask(InspectTask(1, 1.0, Eigen::Vector3d(60, 3, 2)));
  f.stack.ReceiveTask(InspectTask(2, 1.5, Eigen::Vector3d(80, -3, 2)));   // while 1 is in progress
  f.stack.ReceiveTask(InspectTask(3, -1.0, Eigen::Vector3d(60, 400, 2)), "it came from 'planner', not from the ground station");
  f.Run(3.0, std::nullopt);
  f.stack.ReceiveTask(InspectTask(4, 2.0, Eigen::Vector3d(90, 3, 2)));     // its tick has passed
  Task other = InspectTask(6, -1.0, Eigen::Vector3d(90, 3, 2));
  other.vehicle = 9;
  f.stack.ReceiveTask(other);
  f.Run(0.1, std::nullopt);
  EXPECT_NE(FindWith(f.sink, "task_accepted", "task 1:"), nullptr);
  EXPECT_NE(FindWith(f.sink, "task_refused", "task 2: task 1 is in progress"), nullptr);
  EXPECT_NE(FindWith(f.sink, "task_refused", "task 3: it came from 'planner'"), nullptr);
  EXPECT_NE(FindWith(f.sink, "task_refused", "task 4: it arrived after its tick"), nullptr);
  EXPECT_NE(FindWith(f.sink, "task_refused", "task 6: it is for vehicle 9"), nullptr);
  EXPECT_EQ(f.sink.replanned_at.size(), 1u);  // task 1's leg only
}

TEST(OnboardStackTest, ATaskIsRefusedWhileTheOthersPlansAreUnknown) {
  OnboardParams params = Params(false);
  params.fleet_size = 2;
  RecordingSink sink;
  OnboardStack stack(params, std::make_unique<InlineDetourExecutor>(), sink);
  stack.ReceivePlan(test::StraightTrajectory(), 1);
  stack.PrepareBeforeStart();
  stack.ReceiveTask(InspectTask(1, -1.0, Eigen::Vector3d(60, 3, 2)));
  VehicleState state;
  state.p_W = Eigen::Vector3d(0, 0, 2);
  OnboardInput in;
  in.tick = 10;
  in.t = 0.1;
  in.state = &state;
  stack.BeginTick(0.1, 0.0);
  stack.Step(in);
  EXPECT_NE(FindWith(sink, "task_refused", "the plans of 1 of the other 1 vehicles are not known"), nullptr);
  // Once the other's plan of the same plan id is there, the same task is accepted.
  stack.ReceiveFleetPlan(2, test::StraightTrajectory(), 1);
  // The other flies the same lane, so this one is refused too, but now by the certificate.
  stack.ReceiveTask(InspectTask(2, -1.0, Eigen::Vector3d(60, 30, 2)));
  for (std::uint64_t k = 11; k < 40; ++k) {
    in.tick = k;
    in.t = 0.01 * static_cast<double>(k);
    stack.BeginTick(in.t, 0.0);
    stack.Step(in);
  }
  EXPECT_NE(FindWith(sink, "task_refused", "task 2: "), nullptr);  // it would fly into the other's plan
  EXPECT_EQ(FindWith(sink, "task_refused", "task 2: the plans"), nullptr);
}

/// Runs task jobs on the calling thread, or refuses to start them.
class TaskRefusingExecutor final : public DetourExecutor {
 public:
  std::future<DetourPlan> Submit(ReplanJob job) override { return InlineDetourExecutor().Submit(std::move(job)); }
  std::future<TaskLeg> SubmitTask(std::function<TaskLeg()>) override { throw std::runtime_error("no thread"); }
};

TEST(OnboardStackTest, ATaskWhoseJobCannotStartIsRefused) {
  Flight f(false, std::make_unique<TaskRefusingExecutor>());
  f.stack.ReceivePlan(test::StraightTrajectory(), 1);
  f.stack.PrepareBeforeStart();
  f.stack.ReceiveTask(InspectTask(1, 1.0, Eigen::Vector3d(60, 3, 2)));
  f.Run(2.0, std::nullopt);
  EXPECT_NE(FindWith(f.sink, "task_refused", "cannot start planning its leg: no thread"), nullptr);
  EXPECT_EQ(f.stack.task_in_progress(), 0u);
  EXPECT_TRUE(f.sink.replanned_at.empty());
}

}  // namespace
}  // namespace fleet::vehicle
