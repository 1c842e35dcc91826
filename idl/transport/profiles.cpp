#include "idl/transport/profiles.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <utility>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastrtps/attributes/ParticipantAttributes.h>
#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

namespace fleet::dds_edge {

namespace fs = std::filesystem;
namespace xml = eprosima::fastrtps::xmlparser;

namespace {

constexpr const char* kProfilesFileEnv = "FLEET_DDS_PROFILES_FILE";
constexpr const char* kProfileSetEnv = "FLEET_DDS_PROFILE";
constexpr const char* kLegacyTransportEnv = "FLEET_TRANSPORT";
constexpr const char* kFileName = "fleet.xml";

constexpr QosKind kKinds[] = {QosKind::kPlan, QosKind::kLockstep, QosKind::kCoordination, QosKind::kRecord,
                              QosKind::kCommand};
constexpr const char* kParticipantRoles[] = {"participant", "radio"};

std::string Env(const char* name) {
  const char* value = std::getenv(name);
  return value == nullptr ? std::string() : std::string(value);
}

bool HasProfile(const std::string& name, bool participant, bool writer) {
  // The XML layer's own look-up, told not to log: a set overrides only some roles.
  if (participant) {
    eprosima::fastrtps::ParticipantAttributes atts;
    return xml::XMLProfileManager::fillParticipantAttributes(name, atts, false) == xml::XMLP_ret::XML_OK;
  }
  if (writer) {
    eprosima::fastrtps::PublisherAttributes atts;
    return xml::XMLProfileManager::fillPublisherAttributes(name, atts, false) == xml::XMLP_ret::XML_OK;
  }
  eprosima::fastrtps::SubscriberAttributes atts;
  return xml::XMLProfileManager::fillSubscriberAttributes(name, atts, false) == xml::XMLP_ret::XML_OK;
}

}  // namespace

const char* ProfileRole(QosKind kind) {
  switch (kind) {
    case QosKind::kPlan: return "plan";
    case QosKind::kLockstep: return "lockstep";
    case QosKind::kCoordination: return "coordination";
    case QosKind::kRecord: return "record";
    case QosKind::kCommand: return "command";
  }
  return "?";
}

ProfileSource ResolveProfileSource() {
  ProfileSource source;
  source.set = Env(kProfileSetEnv);
  if (source.set.empty() && Env(kLegacyTransportEnv) == "shm") source.set = "shm";
  if (source.set == "default" || source.set == "udp") source.set.clear();

  if (std::string file = Env(kProfilesFileEnv); !file.empty()) {
    source.file = file;  // checked (exists, parses) by Profiles
    return source;
  }
  std::vector<fs::path> candidates;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path().parent_path() / "config" / "dds" / kFileName);  // a build tree
    candidates.push_back(exe.parent_path().parent_path() / "share" / "fleet" / "config" / "dds" / kFileName);  // installed
  }
#ifdef FLEET_SOURCE_DIR
  candidates.push_back(fs::path(FLEET_SOURCE_DIR) / "config" / "dds" / kFileName);
#endif
  std::string looked;
  for (const fs::path& candidate : candidates) {
    if (fs::is_regular_file(candidate, ec)) {
      source.file = fs::weakly_canonical(candidate, ec).string();
      if (ec) source.file = candidate.string();
      return source;
    }
    looked += (looked.empty() ? "" : ", ") + candidate.string();
  }
  throw DdsError("no Fast DDS profile file " + std::string(kFileName) + " (looked at: " + looked + "; set " +
                 kProfilesFileEnv + " to name one)");
}

Profiles::Profiles(ProfileSource source) : source_(std::move(source)) {
  const std::string& file = source_.file;
  if (!fs::is_regular_file(file) || !std::ifstream(file).good()) {
    throw DdsError("DDS profile file " + file + " does not exist or cannot be read");
  }
  {
    // Fast DDS refuses a second load of the same profile names; load each file once.
    static std::mutex mutex;
    static std::set<std::string> loaded;
    std::lock_guard<std::mutex> lock(mutex);
    if (loaded.count(file) == 0) {
      auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
      if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
        throw DdsError("DDS profile file " + file +
                       ": not a valid Fast DDS XML profile file (Fast DDS's parser error is logged above)");
      }
      loaded.insert(file);
    }
  }
  std::string missing;
  const auto need = [&](const std::string& what, bool present) {
    if (!present) missing += (missing.empty() ? "" : ", ") + what;
  };
  for (const char* role : kParticipantRoles) need(std::string("participant ") + role, HasProfile(role, true, false));
  for (const QosKind kind : kKinds) {
    need(std::string("data_writer ") + ProfileRole(kind), HasProfile(ProfileRole(kind), false, true));
    need(std::string("data_reader ") + ProfileRole(kind), HasProfile(ProfileRole(kind), false, false));
  }
  if (!missing.empty()) throw DdsError("DDS profile file " + file + " lacks the profiles " + missing);
  if (!source_.set.empty()) {
    bool any = false;
    for (const char* role : kParticipantRoles) any = any || HasProfile(source_.set + "." + role, true, false);
    for (const QosKind kind : kKinds) {
      const std::string name = source_.set + "." + ProfileRole(kind);
      any = any || HasProfile(name, false, true) || HasProfile(name, false, false);
    }
    any = any || HasProfile(source_.set + ".ros2_writer", false, true);
    if (!any) {
      throw DdsError("DDS profile file " + file + " has no profile set '" + source_.set + "' (no profile named " +
                     source_.set + ".participant, " + source_.set + ".lockstep, ...)");
    }
  }
}

const Profiles& Profiles::Process() {
  static std::once_flag once;
  static std::unique_ptr<Profiles> profiles;
  std::call_once(once, [] { profiles = std::make_unique<Profiles>(ResolveProfileSource()); });
  return *profiles;
}

std::string Profiles::Resolve(Entity entity, const std::string& role) const {
  if (!source_.set.empty()) {
    const std::string name = source_.set + "." + role;
    if (HasProfile(name, entity == Entity::kParticipant, entity == Entity::kWriter)) return name;
  }
  return role;
}

std::string Profiles::Participant(ParticipantRole role) const {
  return Resolve(Entity::kParticipant, role == ParticipantRole::kRadio ? "radio" : "participant");
}
bool Profiles::RadioNeedsOwnParticipant() const {
  auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  eprosima::fastdds::dds::DomainParticipantQos main;
  eprosima::fastdds::dds::DomainParticipantQos radio;
  for (const auto& [role, qos] :
       {std::pair{ParticipantRole::kMain, &main}, std::pair{ParticipantRole::kRadio, &radio}}) {
    if (factory->get_participant_qos_from_profile(Participant(role), *qos) != ReturnCode_t::RETCODE_OK) {
      throw DdsError(source_.file + ": cannot use participant profile " + Participant(role));
    }
  }
  // Transports compare by descriptor: one XML transport_id is one descriptor object.
  return !(main == radio);
}

std::string Profiles::Writer(QosKind kind) const { return Resolve(Entity::kWriter, ProfileRole(kind)); }
std::string Profiles::Reader(QosKind kind) const { return Resolve(Entity::kReader, ProfileRole(kind)); }

std::optional<std::string> Profiles::Ros2Writer() const {
  if (source_.set.empty()) return std::nullopt;
  std::string name = source_.set + ".ros2_writer";
  if (!HasProfile(name, false, true)) return std::nullopt;
  return name;
}

std::string Profiles::Describe() const {
  return source_.set.empty() ? source_.file : source_.file + ", profile set " + source_.set;
}

}  // namespace fleet::dds_edge
