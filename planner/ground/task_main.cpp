// fleet_task: the ground station's tasking tool. Sends one task to one vehicle of a running
// mission (fleet/task, task.idl) and waits for the vehicle's answer on fleet/event.
// scripts/task.sh is its front end. Exit status: 0 the vehicle accepted the task (its leg is
// applied), 1 an error (e.g. a malformed mission file, or stopped by a signal), 2 unheard (the
// vehicle is not listening, did not acknowledge the task in time, or left before answering), 3 refused (the reason is printed: an unknown vehicle, a point out
// of reach, a leg that would break separation, a sender that is not the ground station, a task
// in progress, ...), 64 bad arguments.
#include <chrono>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "config/loader/mission.hpp"
#include "fleet/status.h"
#include "fleet/statusPubSubTypes.h"
#include "fleet/task.h"
#include "fleet/taskPubSubTypes.h"
#include "idl/transport/domain.hpp"
#include "idl/transport/participant.hpp"
#include "idl/transport/process.hpp"
#include "idl/transport/validate.hpp"

namespace {

constexpr int kExitAccepted = 0;
constexpr int kExitError = 1;
constexpr int kExitUnheard = 2;
constexpr int kExitRefused = 3;
constexpr int kExitBadArguments = 64;

struct Answer {
  std::string event;   // task_accepted | task_refused
  std::string detail;  // "task <id>: ..."
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet_task: give a vehicle of a running mission a task (the ground station)"};
  std::string kind;
  int vehicle = 0;
  std::vector<double> point;
  double radius = 1.0;
  std::vector<double> polyline;
  double at = -1.0;
  std::optional<int> domain;
  std::string mission_file;
  double timeout = 30.0;
  std::string identity = fleet::dds_edge::kGroundIdentity;
  std::string log_level = "info";
  app.add_option("kind", kind, "inspect | road")->required()->check(CLI::IsMember({"inspect", "road"}));
  app.add_option("--vehicle", vehicle, "the vehicle tasked")->required()->check(CLI::Range(1, 65535));
  app.add_option("--point", point, "inspect: the point X Y Z [m]")->expected(3);
  app.add_option("--radius", radius, "inspect: pass within this of the point [m] (default 1)")->check(CLI::PositiveNumber);
  app.add_option("--polyline", polyline, "road: the secondary road's centreline X1 Y1 X2 Y2 ... [m]")->expected(4, 128);
  app.add_option("--at", at, "simulation time of the tick the vehicle plans it at [s] (default: its next tick)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--mission", mission_file, "the running mission: its vehicles and its PKI (security.pki)")
      ->check(CLI::ExistingFile);
  app.add_option("--timeout", timeout, "wall seconds to wait for the vehicle to listen, then to acknowledge the task (default 30); its answer comes at the task's tick")
      ->check(CLI::PositiveNumber);
  app.add_option("--domain", domain, "DDS domain id (default: $FLEET_DOMAIN, else 0)");
  std::optional<std::string> run;
  fleet::dds_edge::AddRunOption(app, run);
  app.add_option("--identity", identity,
                 "write as this identity instead of the ground station's (tests: the vehicles refuse it)");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off");
  app.footer("Exit status: 0 accepted (or --help/--version); 1 error (e.g. a malformed mission file); 2 unheard (the "
             "vehicle is not listening, did not acknowledge the task in time, or left before answering); 3 refused, with the "
             "reason; 64 bad arguments.");
  if (const int rc = fleet::dds_edge::ParseCommandLine(app, argc, argv, kExitBadArguments); rc >= 0) return rc;

  try {
    if (kind == "inspect" && point.size() != 3) throw CLI::ValidationError("--point", "inspect needs --point X Y Z");
    if (kind == "road" && (polyline.size() < 4 || polyline.size() % 2 != 0)) {
      throw CLI::ValidationError("--polyline", "road needs --polyline X1 Y1 X2 Y2 ... (pairs, 2 points or more)");
    }
    fleet::dds_edge::InitLogging("task", log_level);
    fleet::dds_edge::InstallStopHandlers();
    fleet::TaskCommand command;
    command.task_id(std::random_device{}() | 1u);
    command.vehicle_id(static_cast<std::uint16_t>(vehicle));
    command.apply_at(at);
    command.kind(kind == "road" ? fleet::TASK_ROAD : fleet::TASK_INSPECT);
    if (kind == "inspect") {
      command.point_x(point[0]);
      command.point_y(point[1]);
      command.point_z(point[2]);
      command.radius(radius);
    } else {
      for (std::size_t i = 0; i + 1 < polyline.size(); i += 2) {
        fleet::GroundPoint q;
        q.x(polyline[i]);
        q.y(polyline[i + 1]);
        command.polyline().push_back(q);
      }
    }
    if (auto why = fleet::dds_edge::Validate(command)) throw CLI::ValidationError("task", *why);

    std::optional<std::filesystem::path> pki;
    if (!mission_file.empty()) {
      const fleet::mission::Mission mission = fleet::mission::LoadMission(mission_file);
      if (mission.FindVehicle(command.vehicle_id()) == nullptr) {
        std::string ids;
        for (const auto& v : mission.vehicles) ids += (ids.empty() ? "" : ", ") + std::to_string(v.id);
        spdlog::error("task refused: vehicle {} is not in the mission {} (its vehicles: {})", vehicle, mission_file, ids);
        return kExitRefused;
      }
      pki = mission.security_pki;
    }

    const std::string source = "vehicle" + std::to_string(vehicle);
    const std::string prefix = "task " + std::to_string(command.task_id()) + ":";
    std::mutex mutex;
    std::condition_variable answered;
    std::optional<Answer> answer;
    bool received = false;
    const auto on_event = [&](const fleet::Event& e) {
      if (e.source().to_string() != source || e.detail().to_string().rfind(prefix, 0) != 0) return;
      std::lock_guard<std::mutex> lock(mutex);
      if (e.event() == "task_received") received = true;
      if (e.event() != "task_accepted" && e.event() != "task_refused") return;
      answer = Answer{e.event().to_string(), e.detail().to_string()};
      answered.notify_all();
    };
    using EventReader = fleet::dds_edge::Reader<fleet::Event, fleet::EventPubSubType>;
    using EventWriter = fleet::dds_edge::Writer<fleet::Event, fleet::EventPubSubType>;
    using TaskWriter = fleet::dds_edge::Writer<fleet::TaskCommand, fleet::TaskCommandPubSubType>;
    const int domain_id = fleet::dds_edge::ResolveDomainId(domain);
    try {
      const std::string joined = fleet::dds_edge::JoinRun(
          domain_id, fleet::dds_edge::Identity(identity, pki),
          mission_file.empty() ? std::nullopt : std::optional<std::filesystem::path>(mission_file), run,
          std::chrono::milliseconds(static_cast<long>(timeout * 1000)));
      spdlog::debug("joining run {} on domain {}", joined, domain_id);
    } catch (const fleet::dds_edge::DdsError& e) {
      spdlog::error("task unheard: {}", e.what());  // no run to join: nobody listens
      return kExitUnheard;
    }
    fleet::dds_edge::Participant participant(domain_id, identity, fleet::dds_edge::ParticipantRole::kMain,
                                             fleet::dds_edge::Identity(identity, pki));
    EventReader answers(participant, fleet::dds_edge::kEventTopic,
                        fleet::dds_edge::EventsFrom({fleet::dds_edge::kAnyVehiclePartition}),
                        fleet::dds_edge::ValidateSample<fleet::Event>, on_event);
    TaskWriter tasks(participant, fleet::dds_edge::kTaskTopic);
    EventWriter events(participant, fleet::dds_edge::kEventTopic);
    participant.Enable();

    // The vehicle listens once its task reader matched this writer and its event writer this
    // reader (an answer written before that match would be lost on the event topic).
    const std::vector<std::string> who = {fleet::dds_edge::VehicleParticipantName(command.vehicle_id())};
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (!tasks.unmatched(who).empty() || !answers.unmatched(who).empty()) {
      if (fleet::dds_edge::StopRequested().load()) return kExitError;
      if (std::chrono::steady_clock::now() > deadline) {
        spdlog::error("unheard: vehicle {} is not listening on domain {} (is the mission running?)", vehicle, domain_id);
        return kExitUnheard;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::ostringstream what;
    what << "task " << command.task_id() << " for vehicle " << vehicle << ": " << kind;
    if (kind == "inspect") {
      what << " point (" << point[0] << ", " << point[1] << ", " << point[2] << ") radius " << radius;
    } else {
      what << " road";
      for (std::size_t i = 0; i + 1 < polyline.size(); i += 2) what << " (" << polyline[i] << ", " << polyline[i + 1] << ")";
    }
    what << " at " << (at < 0 ? std::string("the next tick") : "t = " + std::to_string(at) + " s");
    if (!tasks.Write(command)) return kExitError;
    fleet::Event sent;
    sent.t(at);
    sent.source(identity);
    sent.event("task_sent");
    sent.detail(what.str());
    events.Write(sent);
    spdlog::info("sent {}", what.str());

    // Heard (task_received) within --timeout; then the answer comes at the task's tick, however
    // far ahead that is, unless the vehicle leaves the domain first.
    std::unique_lock<std::mutex> lock(mutex);
    const auto heard_deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    while (!answer) {
      if (fleet::dds_edge::StopRequested().load()) return kExitError;
      if (!received && std::chrono::steady_clock::now() > heard_deadline) {
        spdlog::error("unheard: vehicle {} did not acknowledge task {} within {} s", vehicle, command.task_id(), timeout);
        return kExitUnheard;
      }
      lock.unlock();
      const bool gone = !answers.unmatched(who).empty();
      lock.lock();
      if (gone && !answer) {
        spdlog::error("unheard: vehicle {} left the domain before answering task {}", vehicle, command.task_id());
        return kExitUnheard;
      }
      answered.wait_for(lock, std::chrono::milliseconds(100));
    }
    const Answer got = *answer;
    lock.unlock();
    events.WaitForAcknowledgments(std::chrono::seconds(2));  // task_sent reaches the recorder
    if (got.event == "task_accepted") {
      spdlog::info("accepted by vehicle {}: {}", vehicle, got.detail);
      std::cout << "accepted: " << got.detail << std::endl;
      return kExitAccepted;
    }
    spdlog::error("refused by vehicle {}: {}", vehicle, got.detail);
    std::cout << "refused: " << got.detail << std::endl;
    return kExitRefused;
  } catch (const CLI::Error& e) {
    spdlog::error("{}", e.what());
    return kExitBadArguments;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitError;
  }
}
