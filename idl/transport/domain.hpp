#pragma once
/// The DDS domain id: from the command line, else the FLEET_DOMAIN environment variable, else 0.
/// (Fast DDS reads no environment variable for it.)

#include <optional>

namespace fleet::dds_edge {

inline constexpr int kMaxDomainId = 232;  // highest id the default port mapping allows

/// Throws std::invalid_argument naming the source (flag or FLEET_DOMAIN) and the allowed range.
int ResolveDomainId(std::optional<int> from_command_line);

}  // namespace fleet::dds_edge
