#include "idl/transport/participant.hpp"

#include <sstream>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantFactoryQos.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/rtps/common/Locator.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "idl/transport/domain.hpp"

namespace fleet::dds_edge {

namespace eds = eprosima::fastdds::dds;

namespace {

// The default port mapping's user-traffic multicast port (RTPS: PB + DG · domain + d2).
constexpr std::uint32_t kPortBase = 7400;
constexpr std::uint32_t kDomainGain = 250;
constexpr std::uint32_t kUserMulticastOffset = 1;

}  // namespace

DiscoveryListener::Lookup DiscoveryListener::Find(const eprosima::fastrtps::rtps::GUID_t& writer,
                                                 std::string& partition) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = writers_.find(writer);
  if (it == writers_.end()) return Lookup::kUnknown;
  if (it->second.empty()) return Lookup::kNone;
  if (it->second.size() > 1) return Lookup::kSeveral;
  partition.assign(it->second.front());
  return Lookup::kOne;
}

void DiscoveryListener::Add(const eprosima::fastrtps::rtps::GUID_t& writer, std::vector<std::string> partitions) {
  std::lock_guard<std::mutex> lock(mutex_);
  writers_[writer] = std::move(partitions);
}

void DiscoveryListener::on_publisher_discovery(eds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
  if (info.status == Status::REMOVED_WRITER) {
    std::lock_guard<std::mutex> lock(mutex_);
    writers_.erase(info.info.guid());
    return;
  }
  // Before the writer is matched with any local reader (EDP: the proxy is stored and reported,
  // then paired), so its samples always find it here. Filed by role partition, without the run.
  std::vector<std::string> partitions;
  std::optional<std::string> other;  // another run's identity ("" when it has none)
  bool first = false;                // the first writer of that run seen
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const std::string& wire : info.info.m_qos.m_partition.getNames()) {
      PartitionScope scope = SplitPartition(wire);
      if (!scope.run.empty()) runs_seen_.insert(scope.run);
      if (scope.run == run_) {
        partitions.push_back(std::move(scope.partition));
      } else {
        other = std::move(scope.run);
      }
    }
    if (other) first = other_runs_.insert(*other).second;
  }
  if (!other) {
    Add(info.info.guid(), std::move(partitions));
    return;
  }
  // Never matched with this run's readers (the partitions differ): nothing of it is delivered.
  ++other_run_writers_;
  if (first && report_other_runs_) {
    spdlog::warn("{}: another run is on this DDS domain ({}, seen writing {}): none of its samples reaches this run "
                 "({}), whose partitions are its own", owner_,
                 other->empty() ? std::string("a process without a run identity") : "run " + *other,
                 info.info.topicName().to_string(), run_.empty() ? std::string("no run identity") : "run " + run_);
  }
}

std::vector<std::string> DiscoveryListener::RunsSeen() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {runs_seen_.begin(), runs_seen_.end()};
}

void DiscoveryListener::on_participant_discovery(eds::DomainParticipant*,
                                                 eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
  const std::string name = info.info.m_participantName.to_string();
  std::ostringstream guid;
  guid << info.info.m_guid.guidPrefix;
  if (info.status == Status::CHANGED_QOS_PARTICIPANT) return;
  const bool discovered = info.status == Status::DISCOVERED_PARTICIPANT;
  spdlog::debug("{}: {} participant {} ({})", owner_, discovered ? "discovered" : "lost", name, guid.str());
  std::lock_guard<std::mutex> lock(mutex_);
  if (!discovered) {
    peers_.erase(info.info.m_guid.guidPrefix);
    return;
  }
  Peer& peer = peers_[info.info.m_guid.guidPrefix];
  peer.name = name;
  if (!peer.discovered) peer.discovered = std::chrono::steady_clock::now();
}

void DiscoveryListener::onParticipantAuthentication(eds::DomainParticipant*,
                                                    eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  std::ostringstream guid;
  guid << info.guid.guidPrefix;
  std::string name;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Peer& peer = peers_[info.guid.guidPrefix];
    peer.settled = true;
    name = peer.name.empty() ? "" : peer.name + " ";
  }
  if (info.status == eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
    spdlog::debug("{}: DDS-Security: authenticated participant {}({})", owner_, name, guid.str());
    return;
  }
  const auto n = ++refused_;
  if (n > 5 && n % 100 != 0) return;  // rate-limited: a refused participant keeps trying
  spdlog::info("{}: DDS-Security: refused participant {}({}): authentication or access control failed ({} so far)",
               owner_, name, guid.str(), n);
}

std::vector<std::string> DiscoveryListener::Unmatched(
    const std::vector<eprosima::fastrtps::rtps::GuidPrefix_t>& participants, const std::vector<std::string>& names) const {
  std::set<std::string> matched;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& prefix : participants) {
      if (const auto it = peers_.find(prefix); it != peers_.end()) matched.insert(it->second.name);
    }
  }
  std::vector<std::string> out;
  for (const std::string& name : names) {
    if (matched.count(name) == 0) out.push_back(name);
  }
  return out;
}

void MatchedEndpoints::Change(const eprosima::fastrtps::rtps::InstanceHandle_t& handle, int count_change) {
  const eprosima::fastrtps::rtps::GUID_t endpoint = eprosima::fastrtps::rtps::iHandle2GUID(handle);
  std::lock_guard<std::mutex> lock(mutex_);
  if (count_change > 0) {
    matched_.insert(endpoint);
  } else if (count_change < 0) {
    matched_.erase(endpoint);
  }
}

std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> MatchedEndpoints::Participants() const {
  std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& endpoint : matched_) {
    // The set is ordered by GUID, prefix first: one participant's endpoints are adjacent.
    if (out.empty() || !(out.back() == endpoint.guidPrefix)) out.push_back(endpoint.guidPrefix);
  }
  return out;
}

std::vector<std::string> DiscoveryListener::StuckHandshakes(const std::set<std::string>& names,
                                                            std::chrono::steady_clock::duration after) const {
  const auto now = std::chrono::steady_clock::now();
  std::vector<std::string> stuck;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [prefix, peer] : peers_) {
    if (!peer.settled && peer.discovered && now - *peer.discovered >= after &&
        (names.empty() || names.count(peer.name) != 0)) {
      stuck.push_back(peer.name);
    }
  }
  return stuck;
}

std::string VehicleParticipantName(std::uint16_t id) { return "vehicle" + std::to_string(id); }
std::string RadioParticipantName(std::uint16_t id) { return VehicleParticipantName(id) + "_radio"; }

std::set<std::string> FleetParticipantNames(const std::vector<std::uint16_t>& vehicle_ids, bool radios) {
  std::set<std::string> names{"planner", kSimParticipantName, "recorder"};
  for (const std::uint16_t id : vehicle_ids) {
    names.insert(VehicleParticipantName(id));
    if (radios) names.insert(RadioParticipantName(id));
  }
  return names;
}

std::vector<std::string> Participant::StuckHandshakes(const std::set<std::string>& names) const {
  if (subject_.empty()) return {};
  return discovery_.StuckHandshakes(names, kStuckHandshake);
}

std::vector<std::string> Participant::PendingHandshakes(const std::set<std::string>& names) const {
  if (subject_.empty()) return {};
  return discovery_.StuckHandshakes(names, std::chrono::steady_clock::duration::zero());
}

Participant::Participant(int domain_id, const std::string& name, ParticipantRole role, Identity identity)
    : domain_id_(domain_id), profiles_(Profiles::Process()), identity_(identity.name) {
  auto* factory = eds::DomainParticipantFactory::get_instance();
  const std::string profile = profiles_.Participant(role);
  eds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_.source().file + ": cannot use participant profile " + profile);
  }
  qos.name(name);
  qos.wire_protocol().builtin.mutation_tries = kPortMutationTries;
  try {
    if (const std::optional<std::uint32_t> bytes = ResolveSocketBufferBytes()) {
      // A copy: the profile's descriptor is shared by every participant made from it.
      for (auto& transport : qos.transport().user_transports) {
        if (auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(transport)) {
          auto sized = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(*udp);
          sized->sendBufferSize = *bytes;
          sized->receiveBufferSize = *bytes;
          transport = sized;
        }
      }
    }
  } catch (const std::invalid_argument& e) {
    throw DdsError(e.what());
  }
  if (role == ParticipantRole::kMain) {
    try {
      if (const std::optional<int> id = ResolveParticipantId()) qos.wire_protocol().participant_id = *id;
      auto& builtin = qos.wire_protocol().builtin;
      for (const int peer : ResolveDiscoveryPeers()) {
        eprosima::fastrtps::rtps::Locator_t locator;
        eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, 127, 0, 0, 1);
        locator.port = qos.wire_protocol().port.getUnicastPort(static_cast<std::uint32_t>(domain_id),
                                                              static_cast<std::uint32_t>(peer));
        builtin.initialPeersList.push_back(locator);
      }
    } catch (const std::invalid_argument& e) {
      throw DdsError(e.what());
    }
  }
  std::optional<Credentials> credentials = identity.credentials;
  std::string pki_text;
  if (!credentials && identity.from_environment) {
    if (const std::optional<std::filesystem::path> pki = ResolvePkiDir(identity.pki)) {
      if (identity.name.empty()) {
        throw DdsError("DDS-Security is on (PKI " + pki->string() + ") but participant " + name + " has no identity");
      }
      credentials = CredentialsIn(*pki, identity.name);
      pki_text = " from " + pki->string();
    }
  }
  if (credentials && profiles_.Ros2Writer()) {
    throw DdsError("DDS-Security is on but the profile set " + profiles_.source().set +
                   " also publishes under ROS 2 names, in the default partition, which the fleet's permissions do "
                   "not grant: fly it without security");
  }
  if (credentials) {
    subject_ = CheckCredentials(*credentials);  // throws naming the file
    AddSecurityProperties(*credentials, qos.properties());
  }
  discovery_.set_owner(name);
  run_ = ProcessRun();
  discovery_.set_run(run_);
  // Disabled until Enable(): the participant joins the domain with all its endpoints (see the class).
  {
    static std::mutex factory_mutex;
    std::lock_guard<std::mutex> lock(factory_mutex);
    eds::DomainParticipantFactoryQos factory_qos;
    factory->get_qos(factory_qos);
    if (factory_qos.entity_factory().autoenable_created_entities) {
      factory_qos.entity_factory().autoenable_created_entities = false;
      factory->set_qos(factory_qos);
    }
  }
  // The listener records every remote writer's partitions (readers check samples against them);
  // no status is delivered to it (StatusMask::none): entities keep their own listeners.
  participant_ = factory->create_participant(domain_id, qos, &discovery_, eds::StatusMask::none());
  if (participant_ == nullptr) {
    throw DdsError("cannot create a " + std::string(credentials ? "secure " : "") + "DDS participant on domain " +
                   std::to_string(domain_id) + " from profile " + profile + " (" + profiles_.Describe() + ")" +
                   (credentials ? "; Fast DDS's security error is printed above" : ""));
  }
  if (credentials) {
    spdlog::info("DDS-Security on: participant {} is {} (identity {}{})", name, subject_, identity_, pki_text);
  }
  spdlog::debug("DDS participant {} on domain {}: profile {} of {}", name, domain_id, profile, profiles_.Describe());
  if (!identity_.empty()) {
    publisher_ = PublisherFor(identity_);
  } else {
    publisher_ = participant_->create_publisher(eds::PUBLISHER_QOS_DEFAULT);
  }
  subscriber_ = participant_->create_subscriber(eds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    Destroy();
    throw DdsError("cannot create a publisher or subscriber on domain " + std::to_string(domain_id));
  }
}

void Participant::Enable() {
  if (enabled_) return;
  if (participant_->enable() != ReturnCode_t::RETCODE_OK) {
    throw DdsError("cannot enable the DDS participant on domain " + std::to_string(domain_id_) +
                   (subject_.empty() ? std::string() : " (DDS-Security: Fast DDS's error is printed above)"));
  }
  enabled_ = true;
  const std::string hint =
      subject_.empty() ? std::string() : " (DDS-Security: do the permissions of " + subject_ + " allow it?)";
  for (PendingWriter& w : pending_writers_) {
    if (!w.writer->is_enabled()) throw DdsError("cannot enable " + w.what + hint);
    FileWriter(w.writer, std::move(w.partitions));
  }
  for (const auto& [reader, what] : pending_readers_) {
    if (!reader->is_enabled()) throw DdsError("cannot enable " + what + hint);
  }
  pending_writers_.clear();
  pending_readers_.clear();
}

void Participant::FileWriter(eds::DataWriter* writer, std::vector<std::string> partitions) {
  // The participant's GUID prefix is final once enabled (DDS-Security derives it from the
  // identity): a writer made before keeps the provisional one in DataWriter::guid().
  eprosima::fastrtps::rtps::GUID_t guid(participant_->guid().guidPrefix, writer->guid().entityId);
  discovery_.Add(guid, std::move(partitions));
}

void Participant::Track(eds::DataWriter* writer, std::vector<std::string> partitions, std::string what) {
  if (enabled_) {
    if (!writer->is_enabled()) throw DdsError("cannot enable " + what);
    FileWriter(writer, std::move(partitions));
    return;
  }
  pending_writers_.push_back(PendingWriter{writer, std::move(partitions), std::move(what)});
}

void Participant::Track(eds::DataReader* reader, std::string what) {
  if (enabled_) {
    if (!reader->is_enabled()) throw DdsError("cannot enable " + what);
    return;
  }
  pending_readers_.emplace_back(reader, std::move(what));
}

eds::Publisher* Participant::PublisherFor(const std::string& partition) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = publishers_.find(partition); it != publishers_.end()) return it->second;
  eds::PublisherQos qos = eds::PUBLISHER_QOS_DEFAULT;
  if (!partition.empty()) qos.partition().push_back(ScopedPartition(partition, run_).c_str());
  eds::Publisher* publisher = participant_->create_publisher(qos);
  if (publisher == nullptr) throw DdsError("cannot create a publisher in partition " + partition);
  publishers_[partition] = publisher;
  return publisher;
}

eds::Subscriber* Participant::SubscriberFor(const Partitions& partitions) {
  if (partitions.empty()) return subscriber_;
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = subscribers_.find(partitions); it != subscribers_.end()) return it->second;
  eds::SubscriberQos qos = eds::SUBSCRIBER_QOS_DEFAULT;
  for (const std::string& p : partitions) qos.partition().push_back(ScopedPartition(p, run_).c_str());
  eds::Subscriber* subscriber = participant_->create_subscriber(qos);
  if (subscriber == nullptr) throw DdsError("cannot create a subscriber in partitions " + partitions.front() + "...");
  subscribers_[partitions] = subscriber;
  return subscriber;
}

Participant::~Participant() { Destroy(); }

eds::DataWriterQos Participant::WriterQos(QosKind kind) const {
  const std::string profile = profiles_.Writer(kind);
  eds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_.source().file + ": cannot use data_writer profile " + profile);
  }
  return qos;
}

std::optional<eds::DataWriterQos> Participant::Ros2WriterQos() const {
  const std::optional<std::string> profile = profiles_.Ros2Writer();
  if (!profile) return std::nullopt;
  eds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(*profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_.source().file + ": cannot use data_writer profile " + *profile);
  }
  return qos;
}

eds::DataReaderQos Participant::ReaderQos(QosKind kind) const {
  const std::string profile = profiles_.Reader(kind);
  eds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_.source().file + ": cannot use data_reader profile " + profile);
  }
  for (auto& locator : qos.endpoint().multicast_locator_list) {
    if (locator.port == 0) locator.port = kPortBase + kDomainGain * static_cast<std::uint32_t>(domain_id_) + kUserMulticastOffset;
  }
  return qos;
}

void Participant::Destroy() {
  if (participant_ == nullptr) return;
  if (const std::uint64_t others = discovery_.other_run_writers(); others > 0 && !run_.empty()) {
    spdlog::info("{} writer(s) of other runs were on DDS domain {}; none of their samples reached run {}", others,
                 domain_id_, run_);
  }
  participant_->set_listener(nullptr);
  participant_->delete_contained_entities();
  eds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
}

}  // namespace fleet::dds_edge
