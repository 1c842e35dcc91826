// libFuzzer target: the mission parser, fleet::mission::ParseMission(text, origin).
//
// Any text either loads or is refused with a MissionError; nothing else may escape, and nothing
// may crash, leak or be undefined (the sanitizers). Oracle beyond that: "one mission-file loader,
// shared by every process, validates the whole file" — so whatever it accepts, every process
// must be able to start from: the vehicle's cores (guidance, avoidance, the coordination
// receiver and its fault model), the simulator's (airframe, sensors, obstacles) and the
// recorder's summary; every time fits the processes' clocks (ticks, wall-clock nanoseconds). Any
// exception from those on an accepted mission is a bug (abort).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "config/loader/mission.hpp"
#include "simulator/core/obstacle_field.hpp"
#include "simulator/core/quadrotor.hpp"
#include "simulator/core/sensor_model.hpp"
#include "simulator/analysis/run_summary.hpp"
#include "vehicle/core/coordination_receiver.hpp"
#include "vehicle/core/input_guard.hpp"
#include "vehicle/core/onboard_stack.hpp"
#include "config/loader/vehicle_params.hpp"

namespace {

// The onboard stack's events and logs go nowhere here: only its construction is under test.
struct NullSink final : fleet::vehicle::OnboardSink {
  void Event(double, const std::string&, const std::string&) override {}
  void Log(fleet::vehicle::LogLevel, const std::string&) override {}
  void TrackRejected(const std::string&) override {}
  void Replanned(std::uint64_t, const fleet::planner::Trajectory&) override {}
};

[[noreturn]] void Fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_mission: an accepted mission breaks %s: %s\n", what, detail.c_str());
  std::abort();
}

// The processes count every time of a mission in control ticks (the start tick, timeouts, leads,
// delays) and turn timeouts into nanoseconds of the wall clock (std::chrono): each must fit.
void ExpectTimesFitTheClocks(const fleet::mission::Mission& mission) {
  const auto& sim = mission.simulation;
  const auto fits = [&](double seconds, const char* what) {
    if (!(seconds / sim.dt_ctrl < 0x1p53 && seconds * 1e9 < 0x1p63)) {
      Fail("the clocks", std::string(what) + " = " + std::to_string(seconds) + " s");
    }
  };
  fits(sim.start_time, "simulation.start_time");
  fits(sim.duration.value_or(0.0), "simulation.duration");
  fits(sim.end_margin, "simulation.end_margin");
  fits(sim.delay, "simulation.delay");
  fits(sim.vehicle_timeout, "simulation.vehicle_timeout");
  fits(sim.startup_timeout, "simulation.startup_timeout");
  fits(sim.record_period, "simulation.record_period");
  fits(sim.OverrunBudget(), "simulation.overrun_budget");
  fits(mission.network.neighbor_timeout, "network.neighbor_timeout");
  fits(mission.network.switch_period, "network.switch_period");
  for (const auto& entry : mission.network.schedule) fits(entry.at, "network.schedule[].at");
  fits(mission.avoidance.replan_lead, "avoidance.replan_lead");
  fits(mission.avoidance.horizon, "avoidance.horizon");
  fits(mission.avoidance.t_sep, "avoidance.t_sep");
  for (const auto& v : mission.vehicles) fits(v.start_delay, "vehicles[].start_delay");
  for (const auto& o : mission.obstacles) fits(o.appear_at, "obstacles[].appear_at");
  for (const auto& d : mission.disturbances) {
    fits(d.at, "disturbances[].at");
    fits(d.duration, "disturbances[].duration");
  }
  // The sensors hold delay / dt_ctrl + 1 states, the neighbour tables delay_ticks + 2 per vehicle.
  if (sim.delay / sim.dt_ctrl > 1e5 || mission.network.delay_ticks > 100000) {
    Fail("the memory", "a delay of " + std::to_string(sim.delay / sim.dt_ctrl) + " sensor and " +
                           std::to_string(mission.network.delay_ticks) + " network ticks");
  }
}

void StartEveryProcess(const fleet::mission::Mission& mission) {
  using namespace fleet;
  ExpectTimesFitTheClocks(mission);
  std::vector<std::uint16_t> ids;
  for (const mission::VehicleSpec& v : mission.vehicles) ids.push_back(v.id);
  // Vehicles (at most a few: the cost per input stays small).
  std::size_t started = 0;
  for (const mission::VehicleSpec& v : mission.vehicles) {
    if (++started > 4) break;
    try {
      // What fleet_vehicle constructs (VehicleNode: the onboard stack, CoordinationLink).
      NullSink sink;
      vehicle::OnboardStack stack(vehicle::OnboardParamsFor(mission, v.id),
                                  std::make_unique<vehicle::InlineDetourExecutor>(), sink);
      const vehicle::InputGuardParams guard = vehicle::InputGuardParamsFor(mission, v.id);
      vehicle::TickGuard ticks(guard);
      vehicle::CoordinationGuard messages(guard);
      vehicle::CoordinationReceiver receiver(mission.network, ids, v.id, mission.simulation.dt_ctrl);
      (void)receiver.Delivers(v.id, 0);
    } catch (const std::exception& e) {
      Fail("the vehicle", e.what());
    }
    try {
      sim::Quadrotor body(v.airframe, mission.autopilot, v.initial_position);
      sim::SensorModel sensors(mission.simulation.noise, mission.simulation.delay, mission.simulation.dt_ctrl,
                               mission.simulation.seed, v.id);
      (void)sensors.Measure(body.state());
      // One control period at hover: dt_ctrl / dt_phys physics steps.
      body.Advance(sim::ThrustRateCommand{body.HoverThrust(), Eigen::Vector3d::Zero()}, mission.simulation.dt_ctrl,
                   mission.simulation.dt_phys);
      if (!body.state().p_W.allFinite()) Fail("the simulator", "hover is not finite");
    } catch (const std::exception& e) {
      Fail("the simulator", e.what());
    }
  }
  try {
    std::vector<sim::ObstacleSpec> obstacles;
    for (const mission::ObstacleSpec& o : mission.obstacles) {
      obstacles.push_back(sim::ObstacleSpec{o.id, o.radius, o.position, o.velocity, o.appear_at});
    }
    sim::ObstacleField field(std::move(obstacles));
    if (!field.empty() && !mission.vehicles.empty()) {  // a vehicle's obstacle sensor, as fleet_sim makes it
      sim::ObstacleSensingSpec sensing = mission.obstacle_sensing;
      sim::ObstacleSensor sensor(sensing, mission.simulation.seed, mission.vehicles[0].id, field.size());
      (void)sensor.Sense(field, mission.vehicles[0].initial_position, 0.0);
    }
  } catch (const std::exception& e) {
    Fail("the obstacle field", e.what());
  }
  if (mission.road) {
    for (std::size_t i = 0; i < mission.vehicles.size(); ++i) {
      const double offset = mission::LaneOffset(*mission.road, i, mission.vehicles.size());
      if (!std::isfinite(offset) || !mission::LaneStart(*mission.road, offset).allFinite() ||
          !mission::LaneEnd(*mission.road, offset).allFinite()) {
        Fail("the road lanes", "lane " + std::to_string(i) + " is not finite");
      }
    }
  }
  try {
    sim::RunSummary summary(mission);
    (void)summary.NetworkReport();
  } catch (const std::exception& e) {
    Fail("the recorder", e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fleet::mission::Mission mission;
  try {
    mission = fleet::mission::ParseMission(text, "/fuzz/mission.yaml");
  } catch (const fleet::mission::MissionError&) {
    return 0;  // refused, with a message: the expected outcome for most inputs
  }
  StartEveryProcess(mission);
  return 0;
}
