#include "idl/transport/run_identity.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <mutex>
#include <thread>

#include <openssl/sha.h>
#include <spdlog/spdlog.h>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "fleet/statusPubSubTypes.h"
#include "idl/transport/dds_error.hpp"
#include "idl/transport/domain.hpp"
#include "idl/transport/participant.hpp"
#include "idl/transport/topics.hpp"

namespace fleet::dds_edge {

namespace {

constexpr std::size_t kMissionHashDigits = 8;
constexpr std::size_t kMaxRunIdLength = 40;

std::mutex& RunMutex() {
  static std::mutex mutex;
  return mutex;
}
std::optional<std::string>& RunSlot() {
  static std::optional<std::string> run;
  return run;
}

}  // namespace

std::string MissionHash(const std::filesystem::path& mission_file) {
  std::ifstream in(mission_file, std::ios::binary);
  if (!in) throw DdsError("cannot read the mission file " + mission_file.string() + " (for its hash)");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), digest);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < kMissionHashDigits / 2; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 0xf];
  }
  return out;
}

std::optional<std::string> CheckRunId(const std::string& run) {
  if (run.empty() || run.size() > kMaxRunIdLength) {
    return "a run identity has 1 to " + std::to_string(kMaxRunIdLength) + " characters, '" + run + "' has " +
           std::to_string(run.size());
  }
  for (const char c : run) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || c == '-')) {
      return "a run identity is made of 0-9, a-z and '-': '" + run + "'";
    }
  }
  return std::nullopt;
}

const std::string& ProcessRun() {
  std::lock_guard<std::mutex> lock(RunMutex());
  std::optional<std::string>& run = RunSlot();
  if (!run) {
    const char* env = std::getenv(kRunIdEnv);
    std::string value = env == nullptr ? std::string() : std::string(env);
    if (!value.empty()) {
      if (auto why = CheckRunId(value)) throw DdsError(std::string("$") + kRunIdEnv + ": " + *why);
    }
    run = std::move(value);
  }
  return *run;
}

void SetProcessRun(std::string run) {
  std::lock_guard<std::mutex> lock(RunMutex());
  RunSlot() = std::move(run);
}

std::string ScopedPartition(const std::string& partition, const std::string& run) {
  if (partition.empty() || run.empty()) return partition;
  return partition + kRunSeparator + run;
}

PartitionScope SplitPartition(const std::string& wire) {
  const std::size_t at = wire.rfind(kRunSeparator);
  if (at == std::string::npos) return {wire, ""};
  return {wire.substr(0, at), wire.substr(at + 1)};
}

std::string MissionHashOfRun(const std::string& run) {
  const std::size_t dash = run.find('-');
  return dash == std::string::npos ? std::string() : run.substr(0, dash);
}

std::vector<std::string> FindRuns(int domain, const Identity& identity, const std::string& mission_hash,
                                  std::chrono::milliseconds listen) {
  Participant finder(domain, "run_finder", ParticipantRole::kMain, identity);
  finder.discovery().set_report_other_runs(false);
  // A Discovery Server tells a client only of the writers on the topics it has endpoints on: a
  // reader on the events topic, which every run writes, in a partition nobody writes in (it
  // receives nothing). Not with simple discovery, where it is not needed and where DDS-Security
  // permissions might not grant it.
  if (const char* server = std::getenv("ROS_DISCOVERY_SERVER"); server != nullptr && *server != '\0') {
    auto* subscriber = finder.SubscriberFor({"run_finder"});
    if (subscriber->create_datareader(finder.GetTopic<fleet::EventPubSubType>(kEventTopic.name),
                                      eprosima::fastdds::dds::DATAREADER_QOS_DEFAULT) == nullptr) {
      throw DdsError("cannot create the run finder's reader on " + std::string(kEventTopic.name));
    }
  }
  finder.Enable();
  const auto start = std::chrono::steady_clock::now();
  std::optional<std::chrono::steady_clock::time_point> first_match;
  // Once the mission's first run is seen, a little longer: a second one of the same mission would
  // make the choice ambiguous, and its writers come at about the same time.
  constexpr std::chrono::milliseconds kSettle{250};
  while (true) {
    const std::vector<std::string> runs = finder.discovery().RunsSeen();
    const auto now = std::chrono::steady_clock::now();
    if (!first_match && !mission_hash.empty()) {
      for (const std::string& run : runs) {
        if (MissionHashOfRun(run) == mission_hash) first_match = now;
      }
    }
    if (now - start >= listen || (first_match && now - *first_match >= kSettle)) return runs;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::optional<std::string> JoinDiscoveryServer(int domain) {
  if (const char* set = std::getenv("ROS_DISCOVERY_SERVER"); set != nullptr && *set != '\0') return std::string(set);
  int port = kDiscoveryPortBase + domain;
  if (const char* text = std::getenv("FLEET_DISCOVERY_PORT"); text != nullptr && *text != '\0') {
    const std::optional<long long> value = ParseInteger(text);
    if (!value || *value <= 0 || *value > 65535) {
      throw DdsError(std::string("FLEET_DISCOVERY_PORT = '") + text + "' (must be a UDP port)");
    }
    port = static_cast<int>(*value);
  }
  // Bound already: the server listens there (Fast DDS binds a unicast port without SO_REUSEADDR).
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return std::nullopt;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool taken = ::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0 && errno == EADDRINUSE;
  ::close(fd);
  if (!taken) return std::nullopt;
  const std::string server = "127.0.0.1:" + std::to_string(port);
  ::setenv("ROS_DISCOVERY_SERVER", server.c_str(), 1);
  spdlog::info("a Discovery Server listens on {} (the run's on domain {}): discovering through it", server, domain);
  return server;
}

std::string JoinRun(int domain, const Identity& identity, const std::optional<std::filesystem::path>& mission_file,
                    const std::optional<std::string>& run, std::chrono::milliseconds listen) {
  JoinDiscoveryServer(domain);
  const std::string chosen = [&] {
    if (run) {
      if (auto why = CheckRunId(*run)) throw DdsError("--run: " + *why);
      return *run;
    }
    if (!ProcessRun().empty()) return ProcessRun();
    const std::string hash = mission_file ? MissionHash(*mission_file) : std::string();
    const std::vector<std::string> all = FindRuns(domain, identity, hash, listen);
    std::vector<std::string> runs;
    for (const std::string& r : all) {
      if (hash.empty() || MissionHashOfRun(r) == hash) runs.push_back(r);
    }
    if (runs.size() == 1) return runs.front();
    std::string seen;
    for (const std::string& r : (runs.empty() ? all : runs)) seen += (seen.empty() ? "" : ", ") + r;
    const std::string what =
        mission_file ? "run of mission " + mission_file->string() + " (hash " + hash + ")" : std::string("run");
    if (runs.empty()) {
      throw DdsError("no " + what + " on DDS domain " + std::to_string(domain) + " within " +
                     std::to_string(listen.count()) + " ms" +
                     (seen.empty() ? std::string(" (no run at all)") : " (runs seen: " + seen + ")") +
                     "; is the mission flying, on this domain?");
    }
    throw DdsError("several " + what + "s on DDS domain " + std::to_string(domain) + ": " + seen +
                   "; choose one with --run ID (run_mission.sh prints it, and writes RUNDIR/run_id)");
  }();
  SetProcessRun(chosen);
  return chosen;
}

}  // namespace fleet::dds_edge
