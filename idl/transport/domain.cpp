#include "idl/transport/domain.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

namespace fleet::dds_edge {

std::optional<long long> ParseInteger(const std::string& text) {
  try {
    std::size_t used = 0;
    const long long value = std::stoll(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

int ResolveDomainId(std::optional<int> from_command_line) {
  int id = 0;
  std::string source = "default";
  if (from_command_line) {
    id = *from_command_line;
    source = "--domain";
  } else if (const char* env = std::getenv("FLEET_DOMAIN"); env != nullptr && *env != '\0') {
    source = "FLEET_DOMAIN";
    const std::optional<long long> value = ParseInteger(env);
    if (!value || *value < std::numeric_limits<int>::min() || *value > std::numeric_limits<int>::max()) {
      throw std::invalid_argument(std::string("FLEET_DOMAIN = '") + env +
                                  "' (must be an integer in [0, " + std::to_string(kMaxDomainId) + "])");
    }
    id = static_cast<int>(*value);
  }
  if (id < 0 || id > kMaxDomainId) {
    throw std::invalid_argument(source + " = " + std::to_string(id) + " (must be in [0, " +
                                std::to_string(kMaxDomainId) + "])");
  }
  return id;
}

namespace {

// A participant id in [0, kMaxParticipantId], or -1.
int ParseParticipantId(const std::string& text) {
  const std::optional<long long> id = ParseInteger(text);
  return id && *id >= 0 && *id <= kMaxParticipantId ? static_cast<int>(*id) : -1;
}

const std::string kIdRange = "[0, " + std::to_string(kMaxParticipantId) + "]";

}  // namespace

std::optional<int> ResolveParticipantId() {
  const char* env = std::getenv("FLEET_PARTICIPANT_ID");
  if (env == nullptr || *env == '\0') return std::nullopt;
  const int id = ParseParticipantId(env);
  if (id < 0) {
    throw std::invalid_argument(std::string("FLEET_PARTICIPANT_ID = '") + env + "' (must be an integer in " +
                                kIdRange + ")");
  }
  return id;
}

std::vector<int> ResolveDiscoveryPeers() {
  const char* env = std::getenv("FLEET_DISCOVERY_PEERS");
  std::vector<int> ids;
  if (env == nullptr || *env == '\0') return ids;
  const std::string text(env);
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const int id = ParseParticipantId(text.substr(start, comma - start));
    if (id < 0) {
      throw std::invalid_argument("FLEET_DISCOVERY_PEERS = '" + text + "' (must be participant ids in " + kIdRange +
                                  ", comma-separated)");
    }
    ids.push_back(id);
    start = comma + 1;
  }
  return ids;
}

std::optional<std::uint32_t> ResolveSocketBufferBytes() {
  const char* env = std::getenv("FLEET_SOCKET_BUFFER_BYTES");
  if (env == nullptr || *env == '\0') return std::nullopt;
  constexpr long long kMin = 65536;
  constexpr long long kMax = 1LL << 30;
  const std::optional<long long> bytes = ParseInteger(env);
  if (!bytes || *bytes < kMin || *bytes > kMax) {
    throw std::invalid_argument(std::string("FLEET_SOCKET_BUFFER_BYTES = '") + env + "' (must be bytes in [" +
                                std::to_string(kMin) + ", " + std::to_string(kMax) + "])");
  }
  return static_cast<std::uint32_t>(*bytes);
}

}  // namespace fleet::dds_edge
