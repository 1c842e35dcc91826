#pragma once
/// The DDS domain id: from the command line, else the FLEET_DOMAIN environment variable, else 0.
/// (Fast DDS reads no environment variable for it.)

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fleet::dds_edge {

inline constexpr int kMaxDomainId = 232;  // highest id the default port mapping allows

/// Throws std::invalid_argument naming the source (flag or FLEET_DOMAIN) and the allowed range.
int ResolveDomainId(std::optional<int> from_command_line);

/// `text` as a whole as a decimal integer (the environment variables here), or none.
std::optional<long long> ParseInteger(const std::string& text);

/// The default port mapping gives a domain 250 UDP ports on a host: participant p listens on
/// 7410 + 250 domain + 2p and the next port, so ids above this one are the next domain's ports.
inline constexpr int kMaxParticipantId = 119;

/// How many ports up a participant looks when its own are taken (Fast DDS's default is 100): one
/// made without an id starts at 0 and must climb past every participant of a run of 116 vehicles.
inline constexpr std::uint32_t kPortMutationTries = 2 * (kMaxParticipantId + 1);

/// The participant id the launcher gave this process's main participant ($FLEET_PARTICIPANT_ID),
/// or none: Fast DDS then starts at 0 and tries the next port while its try is taken, and with
/// its default tries the 102nd participant on a host got no unicast port and silently matched
/// nobody. Throws std::invalid_argument naming the value and the range.
std::optional<int> ResolveParticipantId();

/// The participant ids on this host this process's main participant announces itself to
/// ($FLEET_DISCOVERY_PEERS, comma-separated), instead of to the domain's multicast group; empty:
/// to the group, Fast DDS's default. It still hears the group, and answers whoever announces
/// there. The launcher gives a secured fleet's vehicles the ground's ids: a vehicle whose radio
/// travels with the simulator's ticks needs only the ground, and its participant then makes 3
/// authentication handshakes instead of one with every participant. Throws std::invalid_argument.
std::vector<int> ResolveDiscoveryPeers();

/// The send and receive buffer size of the process's UDP sockets ($FLEET_SOCKET_BUFFER_BYTES, in
/// [65536, 2^30]; the kernel caps it at net.core.rmem_max / wmem_max), over the profile's; none:
/// the profile's (the kernel's default, 208 KiB, in config/dds/fleet.xml). The launcher gives a
/// lockstep run 4 MiB: a large fleet's discovery comes in bursts, and with 208 KiB some of 100
/// vehicles missed the simulator's writers for over a minute. Not in realtime, where what a socket
/// queues under overload arrives late: at 50 vehicles commands aged 1.8 s instead of 0.13 s and
/// vehicles left their paths by 7 m instead of being held. Throws std::invalid_argument.
std::optional<std::uint32_t> ResolveSocketBufferBytes();

}  // namespace fleet::dds_edge
