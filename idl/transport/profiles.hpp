#pragma once
/// The Fast DDS XML profiles every process loads (config/dds/fleet.xml): transports, discovery
/// and QoS live there, not in code, so they change without recompiling.
///
/// Which file: $FLEET_DDS_PROFILES_FILE, else config/dds/fleet.xml beside the executable's folder
/// (build/config/dds, which CMake links to the source tree's config/dds), else the source tree's
/// config/dds/fleet.xml. Which set: $FLEET_DDS_PROFILE (NAME), else FLEET_TRANSPORT=shm selects
/// the set "shm" (the older switch), else the default set. A set NAME overrides a role's profile
/// with one named NAME.<role>; the roles it leaves alone keep the default profile <role>.

#include <optional>
#include <string>
#include <vector>

#include "idl/transport/dds_error.hpp"
#include "idl/transport/topics.hpp"

namespace fleet::dds_edge {

/// Which participant a process makes: its main one, or a vehicle's radio (always UDP in the
/// shipped file: a neighbour killed mid-send must not stall it).
enum class ParticipantRole { kMain, kRadio };

struct ProfileSource {
  std::string file;  ///< the XML file
  std::string set;   ///< the profile set; empty: the default set
};

/// The file and set the environment selects (see above). Throws DdsError when no profile file
/// can be found, naming every place looked at.
ProfileSource ResolveProfileSource();

/// A loaded profile file and the profile names a set resolves to.
class Profiles {
 public:
  /// Loads `source.file` into Fast DDS and checks that it holds every role's default profile
  /// and, for a named set, at least one profile of that set. Throws DdsError naming the file
  /// (missing, unreadable, malformed) or the missing profiles. Fast DDS keeps what it loaded for
  /// the process's lifetime; loading one file twice is harmless.
  explicit Profiles(ProfileSource source);

  /// The process's profiles, loaded on first use from ResolveProfileSource(). Throws DdsError.
  static const Profiles& Process();

  /// Profile names: NAME.<role> when the set has it, else <role>.
  std::string Participant(ParticipantRole role) const;
  /// Whether a vehicle's radio needs a participant of its own: only when the radio's participant
  /// profile sets any QoS (transports, discovery, ...) other than the vehicle's main one does (the
  /// "shm" set: the main participant on shared memory, the radio on UDP). Otherwise a second
  /// participant would only double the discovery traffic. Throws DdsError on an unusable profile.
  bool RadioNeedsOwnParticipant() const;
  std::string Writer(QosKind kind) const;
  std::string Reader(QosKind kind) const;
  /// The data_writer profile NAME.ros2_writer of the set NAME, when it has one: then every writer
  /// also publishes its samples under ROS 2 names in the default partition (ros2_names.hpp), with
  /// this QoS. The default set has none (the set "ros2" of the shipped file does).
  std::optional<std::string> Ros2Writer() const;

  const ProfileSource& source() const { return source_; }
  /// "FILE" or "FILE, set NAME", for logs.
  std::string Describe() const;

 private:
  enum class Entity { kParticipant, kWriter, kReader };
  std::string Resolve(Entity entity, const std::string& role) const;

  ProfileSource source_;
};

/// The profile role name of a topic kind ("plan", "lockstep", "coordination", "record", "command").
const char* ProfileRole(QosKind kind);

}  // namespace fleet::dds_edge
