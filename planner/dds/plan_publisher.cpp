#include "planner/dds/plan_publisher.hpp"

#include <chrono>
#include <thread>

#include <spdlog/spdlog.h>

#include "idl/transport/conversions.hpp"

namespace fleet::planner {

PlanPublisher::PlanPublisher(int domain_id, const std::optional<std::filesystem::path>& pki)
    : participant_(domain_id, "planner", dds_edge::ParticipantRole::kMain,
                   dds_edge::Identity(dds_edge::kPlannerIdentity, pki)),
      trajectory_writer_(participant_, dds_edge::kTrajectoryTopic),
      event_writer_(participant_, dds_edge::kEventTopic) {
  participant_.Enable();  // joins the domain with its writers
}

void PlanPublisher::Publish(const mission::FleetPlan& plan, std::uint32_t plan_id) {
  for (const mission::VehiclePlan& vehicle : plan.vehicles) {
    if (!trajectory_writer_.Write(dds_edge::ToIdl(vehicle, plan_id))) {
      throw dds_edge::DdsError("cannot publish the trajectory of vehicle " + std::to_string(vehicle.id));
    }
  }
  fleet::Event event;
  event.t(-1.0);
  event.source("planner");
  event.event("plan_published");
  event.detail("plan " + std::to_string(plan_id) + ", " + std::to_string(plan.vehicles.size()) +
               " trajectories, status " + mission::ToString(plan.status));
  event_writer_.Write(event);
  spdlog::info("published plan {}: {} trajectories on {}", plan_id, plan.vehicles.size(),
               trajectory_writer_.topic_name());
}

bool PlanPublisher::Serve(const std::atomic<bool>& stop, const std::set<std::string>& fleet) {
  int last_matched = -1;
  while (!stop.load()) {
    if (const auto stuck = participant_.StuckHandshakes(fleet); !stuck.empty()) {
      spdlog::warn("DDS-Security: the handshake with {} hangs (Fast DDS 2.9.1); joining the domain again",
                   stuck.front());
      return true;
    }
    if (const int matched = trajectory_writer_.matched(); matched != last_matched) {
      spdlog::info("serving the plan: {} reader(s) matched", matched);
      last_matched = matched;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  event_writer_.WaitForAcknowledgments(std::chrono::seconds(1));
  return false;
}

}  // namespace fleet::planner
