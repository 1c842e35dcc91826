#include "idl/transport/domain.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace fleet::dds_edge {

int ResolveDomainId(std::optional<int> from_command_line) {
  int id = 0;
  std::string source = "default";
  if (from_command_line) {
    id = *from_command_line;
    source = "--domain";
  } else if (const char* env = std::getenv("FLEET_DOMAIN"); env != nullptr && *env != '\0') {
    source = "FLEET_DOMAIN";
    try {
      std::size_t used = 0;
      id = std::stoi(env, &used);
      if (used != std::string(env).size()) throw std::invalid_argument("trailing characters");
    } catch (const std::exception&) {
      throw std::invalid_argument(std::string("FLEET_DOMAIN = '") + env +
                                  "' (must be an integer in [0, " + std::to_string(kMaxDomainId) + "])");
    }
  }
  if (id < 0 || id > kMaxDomainId) {
    throw std::invalid_argument(source + " = " + std::to_string(id) + " (must be in [0, " +
                                std::to_string(kMaxDomainId) + "])");
  }
  return id;
}

std::optional<int> ResolveParticipantId() {
  const char* env = std::getenv("FLEET_PARTICIPANT_ID");
  if (env == nullptr || *env == '\0') return std::nullopt;
  const std::string text(env);
  const std::string range = "[0, " + std::to_string(kMaxParticipantId) + "]";
  int id = -1;
  try {
    std::size_t used = 0;
    id = std::stoi(text, &used);
    if (used != text.size()) id = -1;
  } catch (const std::exception&) {
    id = -1;
  }
  if (id < 0 || id > kMaxParticipantId) {
    throw std::invalid_argument("FLEET_PARTICIPANT_ID = '" + text + "' (must be an integer in " + range + ")");
  }
  return id;
}

}  // namespace fleet::dds_edge
