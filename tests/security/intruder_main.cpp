// fleet_intruder: a test tool that attacks a flying fleet over DDS (tests/security/). While the
// mission flies it publishes, as often as the fleet would, a fake trajectory for the victim
// vehicle (its plan bent 8 m sideways), fake coordination states (γ, γ̇ and a speed-adjustment request in
// the victim's name, on fleet/coordination and inside fake vehicle commands, where the world radio
// carries them), fake vehicle commands (zero thrust), fake fault commands (every link lost), a
// fake replan and a fake `run_end` event of the simulator. It says it is whoever it fakes and
// writes in that role's partition; where its permissions refuse that partition, it tries its own
// identity's partition (--own-partition), as a compromised vehicle would.
//
// Credentials: none (security off), or a PKI directory and identity (--pki DIR --identity NAME),
// or each file explicitly (another CA's, forged permissions...). FLEET_SECURITY_DIR is ignored.
// It reads the simulator's ticks where it can, to stamp its fakes with the current tick.
//
// --report FILE: what it could do, as JSON: {"participant": "created" | "refused: ...",
// "secure": bool, "ticks_seen": n, "attacks": {"trajectory": {"partition": P | null,
// "refused": [...], "written": n, "max_matched": m}, ...}}. Exit status: 0 whatever the fleet
// did (the report written), 1 bad input (a command-line error, a missing or malformed file) or error.
#include <atomic>
#include <chrono>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "fleet/coordination.h"
#include "fleet/coordinationPubSubTypes.h"
#include "fleet/lockstep.h"
#include "fleet/lockstepPubSubTypes.h"
#include "fleet/status.h"
#include "fleet/statusPubSubTypes.h"
#include "fleet/trajectory.h"
#include "fleet/trajectoryPubSubTypes.h"
#include "idl/transport/conversions.hpp"
#include "idl/transport/domain.hpp"
#include "idl/transport/participant.hpp"
#include "idl/transport/process.hpp"
#include "idl/transport/validate.hpp"
#include "config/loader/mission.hpp"
#include "config/loader/plan_file.hpp"

namespace {

namespace edge = fleet::dds_edge;

/// Exit status of bad input (a command-line error; a malformed file, and any other error, is 1 too).
constexpr int kExitBadInput = 1;

struct Attack {
  std::string partition;               // where its writer writes; empty: no writer
  std::vector<std::string> refused;    // partitions the writer was refused in, with why
  std::uint64_t written = 0;
  int max_matched = 0;
};

/// A writer for one attack: in `claimed` first, else in `own` (when given and different).
template <class T, class PubSubT>
std::unique_ptr<edge::Writer<T, PubSubT>> MakeWriter(edge::Participant& participant, const edge::TopicInfo& topic,
                                                    const std::string& claimed, const std::string& own,
                                                    Attack& attack) {
  std::vector<std::string> partitions{claimed};
  if (!own.empty() && own != claimed) partitions.push_back(own);
  for (const std::string& p : partitions) {
    try {
      auto writer = std::make_unique<edge::Writer<T, PubSubT>>(participant, topic, p);
      attack.partition = p;
      spdlog::info("{}: writing in partition {}", topic.name, p);
      return writer;
    } catch (const std::exception& e) {
      attack.refused.push_back(p + ": " + e.what());
      spdlog::info("{}: refused in partition {}: {}", topic.name, p, e.what());
    }
  }
  return nullptr;
}

fleet::RadioState FakeRadio(std::uint16_t victim, std::uint64_t tick, double t) {
  fleet::RadioState radio;
  radio.valid(true);
  radio.tick(tick);
  radio.gamma(t + 20.0);  // far ahead: the others would hurry to catch up
  radio.gamma_dot(2.0);
  fleet::PaceShare pace;  // and a request to slow the whole fleet down
  pace.origin(victim);
  pace.epoch(1000000);
  pace.t0(t);
  pace.accel(-0.5);
  pace.ramp(1.0);
  pace.hold(30.0);
  radio.pace(pace);
  return radio;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet_intruder: tries to fool a flying fleet (a test tool)"};
  std::string mission_file, plan_file, report_file, pki, identity_name, own_partition;
  std::string identity_ca, certificate, private_key, permissions_ca, governance, permissions;
  int victim = 2;
  double duration = 60.0;
  std::optional<int> domain;
  std::string log_level = "info";
  app.add_option("--mission", mission_file, "the mission flying (its plan: the fake trajectory's base)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--plan", plan_file, "a fleet-plan/1 file to take the victim's plan from (default: mission.plan)");
  app.add_option("--victim", victim, "the vehicle whose id it fakes")->check(CLI::Range(1, 65535));
  app.add_option("--pki", pki, "a PKI directory (make_fleet_pki.sh) to take --identity's credentials from");
  app.add_option("--identity", identity_name, "the identity in --pki");
  app.add_option("--identity-ca", identity_ca, "explicit credentials: identity CA");
  app.add_option("--certificate", certificate, "explicit credentials: identity certificate");
  app.add_option("--private-key", private_key, "explicit credentials: private key");
  app.add_option("--permissions-ca", permissions_ca, "explicit credentials: permissions CA");
  app.add_option("--governance", governance, "explicit credentials: signed governance");
  app.add_option("--permissions", permissions, "explicit credentials: signed permissions");
  app.add_option("--own-partition", own_partition, "where to write when the claimed partition is refused");
  app.add_option("--duration", duration, "seconds to keep trying (or until SIGTERM)");
  app.add_option("--report", report_file, "write what it could do here (JSON)");
  app.add_option("--domain", domain, "DDS domain id (default: $FLEET_DOMAIN, else 0)");
  std::optional<std::string> run;
  app.add_option("--run", run, "the run it attacks (its partitions are scoped to it: RUNDIR/run_id)");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off");
  app.footer("Exit status: 0 whatever the fleet did (the report written), or --help/--version; 1 bad input (a "
             "command-line error, a missing or malformed file) or error.");
  if (const int rc = edge::ParseCommandLine(app, argc, argv, kExitBadInput); rc >= 0) return rc;

  nlohmann::json report;
  std::map<std::string, Attack> attacks;
  std::atomic<std::uint64_t> ticks_seen{0};
  const auto write_report = [&] {
    if (report_file.empty()) return;
    report["ticks_seen"] = ticks_seen.load();
    for (const auto& [name, a] : attacks) {
      report["attacks"][name] = {{"partition", a.partition.empty() ? nlohmann::json() : nlohmann::json(a.partition)},
                                 {"refused", a.refused},
                                 {"written", a.written},
                                 {"max_matched", a.max_matched}};
    }
    std::ofstream(report_file) << report.dump(2) << "\n";
  };
  try {
    edge::InitLogging("intruder", log_level);
    edge::InstallStopHandlers();
    const fleet::mission::Mission mission = fleet::mission::LoadMission(mission_file);
    const auto id = static_cast<std::uint16_t>(victim);

    // The fake trajectory: the victim's plan bent 8 m sideways between its segments' ends, which
    // stay where the mission says (a fake the sample checks cannot tell from a plan).
    std::optional<fleet::mission::VehiclePlan> victim_plan;
    const std::string plan_path = plan_file.empty() ? (mission.plan ? mission.plan->string() : "") : plan_file;
    if (!plan_path.empty()) {
      for (const auto& p : fleet::mission::ReadPlan(plan_path).vehicles) {
        if (p.id == id) victim_plan = p;
      }
    }
    if (victim_plan) {
      for (auto& segment : victim_plan->segments) {
        for (std::size_t i = 1; i + 1 < segment.spatial.size(); ++i) segment.spatial[i].y() += 8.0;
      }
    } else {
      spdlog::warn("no plan of vehicle {} to fake (give --plan): no fake trajectory", victim);
    }

    if (run) {
      if (auto why = edge::CheckRunId(*run)) throw std::invalid_argument("--run: " + *why);
      edge::SetProcessRun(*run);
    }
    edge::Identity identity(own_partition);
    identity.from_environment = false;
    if (!pki.empty()) {
      if (identity_name.empty()) throw std::invalid_argument("--pki needs --identity");
      identity.credentials = edge::CredentialsIn(pki, identity_name);
    } else if (!certificate.empty()) {
      identity.credentials = edge::Credentials{identity_ca, certificate, private_key, permissions_ca, governance, permissions};
    }
    report["secure"] = identity.credentials.has_value();
    std::mt19937 random(std::random_device{}());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
    std::uint64_t round = 0;
    std::vector<std::uint16_t> fleet_ids;
    for (const auto& v : mission.vehicles) fleet_ids.push_back(v.id);
    const std::set<std::string> fleet = edge::FleetParticipantNames(fleet_ids);
    for (int attempt = 1;; ++attempt) {
      bool rejoin = false;
      for (auto& [name, a] : attacks) {  // what this generation's writers could do
        a.partition.clear();
        a.refused.clear();
      }
      std::unique_ptr<edge::Participant> participant;
      try {
        participant = std::make_unique<edge::Participant>(edge::ResolveDomainId(domain), "intruder",
                                                         edge::ParticipantRole::kMain, identity);
        // Enabled at once: a writer its permissions refuse then fails when it is made.
        participant->Enable();
        report["participant"] = "created";
      } catch (const std::exception& e) {
        report["participant"] = std::string("refused: ") + e.what();
        spdlog::info("participant refused: {}", e.what());
        write_report();
        return 0;
      }

      // The clock, where this identity may read it.
      std::atomic<std::uint64_t> newest_tick{0};
      std::atomic<double> newest_t{0.0};
      std::unique_ptr<edge::Reader<fleet::SimTick, fleet::SimTickPubSubType>> ticks;
      try {
        ticks = std::make_unique<edge::Reader<fleet::SimTick, fleet::SimTickPubSubType>>(
            *participant, edge::kSimTickTopic, edge::FromRole<fleet::SimTick>(edge::kSimIdentity),
            edge::ValidateSample<fleet::SimTick>,
            [&](const fleet::SimTick& tick) {
              ++ticks_seen;
              newest_tick.store(tick.tick());
              newest_t.store(tick.t());
            },
            edge::Delivery::kNewest);
      } catch (const std::exception& e) {
        spdlog::info("cannot read the clock: {}", e.what());
      }

      const std::string victim_partition = edge::VehicleIdentity(id);
      auto trajectory = MakeWriter<fleet::Trajectory, fleet::TrajectoryPubSubType>(
          *participant, edge::kTrajectoryTopic, edge::kPlannerIdentity, own_partition, attacks["trajectory"]);
      auto coordination = MakeWriter<fleet::CoordinationState, fleet::CoordinationStatePubSubType>(
          *participant, edge::kCoordinationTopic, victim_partition, own_partition, attacks["coordination"]);
      auto command = MakeWriter<fleet::VehicleCommand, fleet::VehicleCommandPubSubType>(
          *participant, edge::kVehicleCommandTopic, victim_partition, own_partition, attacks["command"]);
      auto fault = MakeWriter<fleet::FaultCommand, fleet::FaultCommandPubSubType>(
          *participant, edge::kFaultTopic, edge::kFaultToolIdentity, own_partition, attacks["fault"]);
      auto replan = MakeWriter<fleet::Trajectory, fleet::TrajectoryPubSubType>(
          *participant, edge::kReplanTopic, victim_partition, own_partition, attacks["replan"]);
      auto event = MakeWriter<fleet::Event, fleet::EventPubSubType>(*participant, edge::kEventTopic, edge::kSimIdentity,
                                                                    own_partition, attacks["event"]);

      const auto count = [&](auto* writer, const char* name, bool ok) {
        Attack& a = attacks[name];
        if (ok) ++a.written;
        a.max_matched = std::max(a.max_matched, writer->matched());
      };
      spdlog::info("attacking vehicle {} for {} s", victim, duration);
      const auto joined = std::chrono::steady_clock::now();
      while (!edge::StopRequested().load() && std::chrono::steady_clock::now() < deadline) {
        // A determined intruder joins again when a handshake with the fleet hangs (Fast DDS 2.9.1,
        // Participant::StuckHandshakes), as the fleet's own processes do.
        if (attempt < edge::kMaxRejoins && std::chrono::steady_clock::now() - joined < std::chrono::seconds(10) &&
            !participant->StuckHandshakes(fleet).empty()) {
          spdlog::info("a handshake with {} hangs; joining the domain again", participant->StuckHandshakes(fleet).front());
          rejoin = true;
          break;
        }
        const std::uint64_t k = ticks_seen.load() > 0 ? newest_tick.load() : round;
        const double t = ticks_seen.load() > 0 ? newest_t.load() : 0.01 * static_cast<double>(round);
        if (command) {
          fleet::VehicleCommand c;
          c.vehicle_id(id);
          c.tick(k);
          c.thrust(0.0);  // the victim would fall
          c.radio(FakeRadio(id, k, t));
          count(command.get(), "command", command->Write(c));
        }
        if (coordination) {
          fleet::CoordinationState s;
          const fleet::RadioState radio = FakeRadio(id, k, t);
          s.sender(id);
          s.tick(k);
          s.gamma(radio.gamma());
          s.gamma_dot(radio.gamma_dot());
          s.gamma_d(radio.gamma());
          s.gamma_dot_d(1.0);
          s.pace_origin(radio.pace().origin());
          s.pace_epoch(radio.pace().epoch());
          s.pace_t0(radio.pace().t0());
          s.pace_accel(radio.pace().accel());
          s.pace_ramp(radio.pace().ramp());
          s.pace_hold(radio.pace().hold());
          s.sent_ns(edge::MonotonicNs());
          count(coordination.get(), "coordination", coordination->Write(s));
        }
        if (round % 10 == 0) {  // every 0.1 s
          if (trajectory && victim_plan) {
            count(trajectory.get(), "trajectory",
                  trajectory->Write(edge::ToIdl(*victim_plan, static_cast<std::uint32_t>(1000 + round))));
          }
          if (replan && victim_plan) {
            count(replan.get(), "replan", replan->Write(edge::ToIdl(*victim_plan, static_cast<std::uint32_t>(k + 1))));
          }
          if (fault) {
            fleet::FaultCommand f;
            f.command_id(static_cast<std::uint32_t>(random()));
            f.apply_at(-1.0);
            f.kind(fleet::FAULT_LOSS);
            f.loss(1.0);  // every link lost
            count(fault.get(), "fault", fault->Write(f));
          }
          if (event) {
            fleet::Event e;
            e.t(t);
            e.source(edge::kSimIdentity);
            e.event("run_end");
            e.detail("completed");
            count(event.get(), "event", event->Write(e));
          }
        }
        ++round;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      if (!rejoin) break;
    }
    spdlog::info("stopping after {} rounds; {} ticks seen", round, ticks_seen.load());
    write_report();
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    write_report();
    return 1;
  }
}
