#pragma once
/// One DomainParticipant per process, and typed writers and readers on it.
///
/// RAII throughout: a Writer or Reader deletes its entity when destroyed, the Participant deletes
/// whatever is left and then itself, also after a partial initialisation failure. Declare the
/// Participant before the Writers and Readers that use it so it is destroyed last.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <spdlog/spdlog.h>

#include "idl/transport/dds_error.hpp"
#include "idl/transport/origin.hpp"
#include "idl/transport/profiles.hpp"
#include "idl/transport/rejection_log.hpp"
#include "idl/transport/ros2_names.hpp"
#include "idl/transport/run_identity.hpp"
#include "idl/transport/security.hpp"
#include "idl/transport/topics.hpp"

namespace fleet::dds_edge {

/// Who a participant is (origin.hpp): its identity names the partition its writers publish in
/// and, with DDS-Security on, its credentials in the fleet's PKI (security.hpp).
struct Identity {
  Identity() = default;
  explicit Identity(std::string identity_name, std::optional<std::filesystem::path> pki_dir = std::nullopt)
      : name(std::move(identity_name)), pki(std::move(pki_dir)) {}

  std::string name;  ///< planner | sim | recorder | fault_tool | vehicle_<id>; empty: no partition, no security
  /// The mission's security.pki: the PKI when FLEET_SECURITY_DIR is not set.
  std::optional<std::filesystem::path> pki;
  /// Explicit credentials (test tools): override FLEET_SECURITY_DIR and `pki`.
  std::optional<Credentials> credentials;
  /// false: FLEET_SECURITY_DIR and `pki` are not looked at (security only with `credentials`).
  bool from_environment = true;
};

/// A participant's listener. It files the partitions every writer seen by the participant
/// publishes in, by writer GUID: remote ones from discovery (Fast DDS reports a writer before it
/// can match a reader, so a sample never comes from a writer not listed here), local ones when
/// created; a reader looks up the writer of each sample (SampleInfo::publication_handle) to check
/// its payload against the partition. And it follows the remote participants' authentication.
class DiscoveryListener : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  enum class Lookup { kOne, kUnknown, kNone, kSeveral };
  /// The writer's partition into `partition` (its capacity reused: no allocation) when it
  /// publishes in exactly one.
  Lookup Find(const eprosima::fastrtps::rtps::GUID_t& writer, std::string& partition) const;
  void Add(const eprosima::fastrtps::rtps::GUID_t& writer, std::vector<std::string> partitions);

  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  /// Logs (debug) the participants discovered and lost, by name.
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  /// DDS-Security: logs the remote participants refused (info: "refused participant ...", and how
  /// many so far: the first 5, then every 100th) and authenticated (debug).
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant* participant,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;

  /// Of `names`, those that no participant in `participants` is named in discovery (in the order
  /// given): whose endpoints a writer or reader is not matched with (MatchedEndpoints).
  std::vector<std::string> Unmatched(const std::vector<eprosima::fastrtps::rtps::GuidPrefix_t>& participants,
                                     const std::vector<std::string>& names) const;

  /// The name of the participant this listener belongs to (for its logs).
  void set_owner(std::string name) { owner_ = std::move(name); }
  /// The participant's run (run_identity.hpp): remote partitions are filed without it, and a writer
  /// of another run is counted and, the first time, logged (unless `set_report_other_runs(false)`).
  void set_run(std::string run) { run_ = std::move(run); }
  void set_report_other_runs(bool report) { report_other_runs_ = report; }
  /// The run identities of the writers discovered so far (their partitions' scopes), in order.
  std::vector<std::string> RunsSeen() const;
  /// Writers discovered that belong to another run (or to none, when this participant has one).
  std::uint64_t other_run_writers() const { return other_run_writers_; }

  /// DDS-Security: the remote participants named in `names` (empty: any) discovered at least
  /// `after` ago whose authentication has neither succeeded nor failed (Participant::StuckHandshakes).
  std::vector<std::string> StuckHandshakes(const std::set<std::string>& names,
                                           std::chrono::steady_clock::duration after) const;

 private:
  struct Peer {
    std::string name;
    std::optional<std::chrono::steady_clock::time_point> discovered;
    bool settled = false;  // authenticated or refused
  };
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::vector<std::string>> writers_;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, Peer> peers_;
  std::string owner_;
  std::atomic<std::uint64_t> refused_{0};
  std::string run_;
  bool report_other_runs_ = true;
  std::set<std::string> runs_seen_;  // under mutex_
  std::set<std::string> other_runs_;  // under mutex_
  std::atomic<std::uint64_t> other_run_writers_{0};
};

/// The remote endpoints a writer or reader is matched with, from its listener's matched-status
/// callbacks: which participants it hears or reaches, where a count of matches cannot tell an
/// expected peer from anybody else that matched (another participant with the same rights).
class MatchedEndpoints {
 public:
  /// A match (+1) or unmatch (−1) of the remote endpoint `handle`.
  void Change(const eprosima::fastrtps::rtps::InstanceHandle_t& handle, int count_change);
  /// The participants of the endpoints matched now, one entry per participant.
  std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> Participants() const;

 private:
  mutable std::mutex mutex_;
  std::set<eprosima::fastrtps::rtps::GUID_t> matched_;
};

/// The exit status of a process that leaves the domain to join it again (see StuckHandshakes);
/// its main() makes its node again, at most kMaxRejoins times.
inline constexpr int kExitRejoin = 75;
inline constexpr int kMaxRejoins = 8;
/// How long a handshake may take before it counts as stuck (they take 0.1 s, or 1 s with one
/// resend of a request the other side dropped because it had not discovered this one yet).
inline constexpr std::chrono::seconds kStuckHandshake{4};
/// The DDS participant name of vehicle `id`'s main participant ("vehicle<id>") and of its DDS
/// radio's own participant ("vehicle<id>_radio", where it has one: vehicle/dds/dds_radio.hpp): the
/// names discovery and the rejoin logic know them by.
std::string VehicleParticipantName(std::uint16_t id);
std::string RadioParticipantName(std::uint16_t id);
/// The simulator's participant name.
inline constexpr const char* kSimParticipantName = "sim";

/// The participant names of a fleet: planner, sim, recorder, vehicle<id>, and vehicle<id>_radio
/// with `radios` (a DDS radio's own participant, where it has one: only the vehicles' radios and
/// the fault tool talk to those, so the planner, the simulator and the recorder need not wait for
/// a handshake with them).
std::set<std::string> FleetParticipantNames(const std::vector<std::uint16_t>& vehicle_ids, bool radios = true);

/// Transports and QoS come from the process's XML profiles (profiles.hpp, config/dds/fleet.xml).
/// The default set is UDPv4 only with data-sharing off: Fast DDS's shared-memory transport and
/// data-sharing lock interprocess mutexes in shared memory, and a vehicle killed (SIGKILL) inside
/// such a section stalled the simulator ("Interprocess mutex timeout ... owner died without
/// unlocking?") and its peers for seconds; a dead process must never take others down. The set
/// "shm" opts into shared memory and data-sharing (about 20 % faster lockstep, docs/results.md) for
/// runs where no process is killed; a DDS radio gets a participant of its own on UDP even then
/// (vehicle/dds/dds_radio.hpp).
///
/// Writers publish in the partition of the participant's identity; each reader subscribes to
/// the partitions it names (origin.hpp). With DDS-Security on (security.hpp) the participant
/// authenticates with its identity's credentials, which are checked first.
///
/// A participant is made disabled: it joins the domain (discovery, the security handshakes) only
/// when Enable() is called, once its owner has made its writers and readers. With DDS-Security,
/// endpoints made while a remote participant was being authenticated sometimes never exchanged
/// their keys with it in Fast DDS 2.9.1 (a vehicle and the simulator that never matched, about one
/// start in four); announced with all its endpoints, a participant matched every time.
class Participant {
 public:
  /// Creates the participant (named `name` in discovery) on `domain_id` from the profile of
  /// `role`, as `identity`. Throws DdsError (also when the profile file is missing or malformed,
  /// or a credential file is missing or bad: the message names the file).
  Participant(int domain_id, const std::string& name, ParticipantRole role = ParticipantRole::kMain,
              Identity identity = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// The topic `name` for type PubSubT, registering the type and creating the topic once.
  template <class PubSubT>
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& name) {
    return GetTopicOfType<PubSubT>(name);
  }
  /// The ROS 2 twin of the topic `name` (ros2_names.hpp): rt/<name>, PubSubT under its ROS 2 type
  /// name, without a key.
  template <class PubSubT>
  eprosima::fastdds::dds::Topic* GetRos2Topic(const std::string& name) {
    return GetTopicOfType<Ros2TypeSupport<PubSubT>>(Ros2TopicName(name));
  }

  /// The QoS of the ROS 2 twins of the writers (Profiles::Ros2Writer), or nullopt when the profile
  /// set publishes none. Throws DdsError.
  std::optional<eprosima::fastdds::dds::DataWriterQos> Ros2WriterQos() const;
  /// The publisher of the ROS 2 twins: the default partition, where ROS 2 readers are.
  eprosima::fastdds::dds::Publisher* Ros2Publisher() { return PublisherFor(""); }

 private:
  template <class TypeSupportT>
  eprosima::fastdds::dds::Topic* GetTopicOfType(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = topics_.find(name); it != topics_.end()) return it->second;
    eprosima::fastdds::dds::TypeSupport type(new TypeSupportT());
    // The types' TypeObjects stay local (the SQL content filter reads them): announced in
    // discovery they crash Fast DDS 2.9.1's type discovery on sequence members
    // (TypeObjectFactory::get_sequence_identifier, seen here), and discovery stays as before.
    type->auto_fill_type_information(false);
    type->auto_fill_type_object(false);
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot register type " + type.get_type_name() + " for topic " + name);
    }
    auto* topic = participant_->create_topic(name, type.get_type_name(),
                                             eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw DdsError("cannot create topic " + name);
    topics_[name] = topic;
    return topic;
  }

 public:

  /// A content-filtered view `name` of the topic `topic` (DDS-SQL `expression` with %n
  /// `parameters`; an empty expression passes everything), created once; the participant deletes
  /// it. Fast DDS evaluates it on the writer side for unicast readers, on the reader side for
  /// multicast ones, before the listener either way. With `filter_class` and its `factory` (which
  /// must outlive the participant; registered here once) the filter is that class's instead of
  /// DDS-SQL. Throws DdsError.
  template <class PubSubT>
  eprosima::fastdds::dds::ContentFilteredTopic* GetFilteredTopic(
      const std::string& name, const TopicInfo& topic, const std::string& expression,
      const std::vector<std::string>& parameters, const char* filter_class = nullptr,
      eprosima::fastdds::dds::IContentFilterFactory* factory = nullptr) {
    auto* related = GetTopic<PubSubT>(topic.name);
    std::lock_guard<std::mutex> lock(mutex_);
    if (filter_class != nullptr) {
      auto* registered = participant_->lookup_content_filter_factory(filter_class);
      if (registered != nullptr && registered != factory) {
        throw DdsError(std::string("another factory is registered for the content filter class ") + filter_class);
      }
      if (registered == nullptr &&
          participant_->register_content_filter_factory(filter_class, factory) != ReturnCode_t::RETCODE_OK) {
        throw DdsError(std::string("cannot register the content filter class ") + filter_class);
      }
    }
    auto* filtered = filter_class != nullptr
                         ? participant_->create_contentfilteredtopic(name, related, expression, parameters, filter_class)
                         : participant_->create_contentfilteredtopic(name, related, expression, parameters);
    if (filtered == nullptr) throw DdsError("cannot create the filtered topic " + name + " on " + topic.name);
    return filtered;
  }

  /// The QoS of a topic kind's writers and readers, from its profile. A reader's multicast
  /// locator with port 0 gets this domain's user multicast port. Throws DdsError.
  eprosima::fastdds::dds::DataWriterQos WriterQos(QosKind kind) const;
  eprosima::fastdds::dds::DataReaderQos ReaderQos(QosKind kind) const;

  /// Joins the domain with every writer and reader made so far (later ones join as they are made).
  /// Throws DdsError when one cannot be enabled (DDS-Security: its permissions refuse it).
  /// Idempotent.
  void Enable();
  bool enabled() const { return enabled_; }

  /// A writer or reader made on this participant: the writer's partitions are filed for this
  /// participant's readers (its GUID is final only once enabled); before Enable() the entity is
  /// checked when it is enabled. `what` names it in errors.
  void Track(eprosima::fastdds::dds::DataWriter* writer, std::vector<std::string> partitions, std::string what);
  void Track(eprosima::fastdds::dds::DataReader* reader, std::string what);

  /// The publisher of the identity's partition (no partition without an identity).
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  /// A publisher in `partition` (test tools that write where their identity may not), made once.
  eprosima::fastdds::dds::Publisher* PublisherFor(const std::string& partition);
  /// The subscriber of a set of partitions, made once. Throws DdsError.
  eprosima::fastdds::dds::Subscriber* SubscriberFor(const Partitions& partitions);
  int domain_id() const { return domain_id_; }
  const std::string& identity() const { return identity_; }
  /// DDS-Security on: the fleet's participants (among `names`; empty: any) this one discovered more than
  /// kStuckHandshake ago and neither authenticated nor refused. Fast DDS 2.9.1 leaves about one
  /// handshake in 25 hanging for good when many participants start together (both sides
  /// discovered each other, no error, no retry that helps); a process that sees one before its
  /// run starts leaves the domain and joins again with a new participant (kExitRejoin). Empty
  /// with security off.
  std::vector<std::string> StuckHandshakes(const std::set<std::string>& names) const;
  /// Like StuckHandshakes, but every handshake under way, however young (empty with security off).
  std::vector<std::string> PendingHandshakes(const std::set<std::string>& names) const;
  /// DDS-Security on: the certificate's subject; empty when off.
  const std::string& secure_subject() const { return subject_; }
  DiscoveryListener& discovery() { return discovery_; }

 private:
  void Destroy();

  int domain_id_;
  const Profiles& profiles_;
  std::string identity_;
  std::string subject_;
  std::string run_;  // the process's run (run_identity.hpp): its partitions are scoped to it
  DiscoveryListener discovery_;  // the participant's listener: outlives the participant
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;  // reads any default-partition writer
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, eprosima::fastdds::dds::Publisher*> publishers_;
  std::map<Partitions, eprosima::fastdds::dds::Subscriber*> subscribers_;
  bool enabled_ = false;
  struct PendingWriter {
    eprosima::fastdds::dds::DataWriter* writer;
    std::vector<std::string> partitions;
    std::string what;
  };
  std::vector<PendingWriter> pending_writers_;  // made before Enable()
  std::vector<std::pair<eprosima::fastdds::dds::DataReader*, std::string>> pending_readers_;
  void FileWriter(eprosima::fastdds::dds::DataWriter* writer, std::vector<std::string> partitions);
};

/// A typed writer. Write() logs a failure with the topic name and returns false.
template <class T, class PubSubT>
class Writer {
 public:
  /// A writer in the partition of the participant's identity.
  Writer(Participant& participant, const TopicInfo& topic)
      : Writer(participant, topic, participant.publisher(), participant.identity()) {}
  /// A writer in `partition` (test tools: DDS-Security refuses it unless the permissions allow).
  Writer(Participant& participant, const TopicInfo& topic, const std::string& partition)
      : Writer(participant, topic, participant.PublisherFor(partition), partition) {}
  ~Writer() {
    writer_->set_listener(nullptr);
    publisher_->delete_datawriter(writer_);
    if (ros2_writer_ != nullptr) ros2_publisher_->delete_datawriter(ros2_writer_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  bool Write(const T& sample) {
    // The ROS 2 twin first and never in the way: KEEP_LAST, it drops for a slow ROS 2 reader.
    if (ros2_writer_ != nullptr && !ros2_writer_->write(const_cast<T*>(&sample)) && !ros2_failed_) {
      ros2_failed_ = true;
      spdlog::warn("{}: a write of its ROS 2 twin {} failed (said once)", name_, Ros2TopicName(name_));
    }
    if (writer_->write(const_cast<T*>(&sample))) return true;
    spdlog::warn("{}: write failed", name_);
    return false;
  }

  /// Number of matched readers.
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return status.current_count;
  }
  /// Of the participants `names`, those none of whose readers is matched now: readiness by who
  /// matched, where a count would also count a stranger with the same rights.
  std::vector<std::string> unmatched(const std::vector<std::string>& names) const {
    return discovery_.Unmatched(listener_.matched.Participants(), names);
  }

  /// Waits until at least `count` readers matched; false on timeout or when `stop` is set.
  bool WaitForMatches(int count, std::chrono::milliseconds timeout, const std::atomic<bool>& stop) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (matched() < count) {
      if (stop.load() || std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }

  /// Waits until every matched reliable reader acknowledged what was written.
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) {
    const auto seconds = std::chrono::duration<double>(timeout).count();
    return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(seconds)) ==
           ReturnCode_t::RETCODE_OK;
  }

  const std::string& topic_name() const { return name_; }

 private:
  Writer(Participant& participant, const TopicInfo& topic, eprosima::fastdds::dds::Publisher* publisher,
         const std::string& partition)
      : publisher_(publisher), name_(topic.name), discovery_(participant.discovery()) {
    writer_ = publisher_->create_datawriter(participant.GetTopic<PubSubT>(topic.name), participant.WriterQos(topic.qos),
                                            &listener_);
    if (writer_ == nullptr) {
      throw DdsError(std::string("cannot create a writer on ") + topic.name +
                     (partition.empty() ? std::string() : " in partition " + partition) +
                     (participant.secure_subject().empty()
                          ? std::string()
                          : " (DDS-Security: do the permissions of " + participant.secure_subject() + " allow it?)"));
    }
    // Its own samples are checked like anybody's by this participant's readers.
    participant.Track(writer_, partition.empty() ? std::vector<std::string>{} : std::vector<std::string>{partition},
                      std::string("the writer on ") + topic.name +
                          (partition.empty() ? std::string() : " in partition " + partition));
    if (const auto ros2_qos = participant.Ros2WriterQos()) {
      ros2_publisher_ = participant.Ros2Publisher();
      ros2_writer_ = ros2_publisher_->create_datawriter(participant.GetRos2Topic<PubSubT>(topic.name), *ros2_qos);
      const std::string what = "the ROS 2 writer on " + Ros2TopicName(topic.name);
      if (ros2_writer_ == nullptr) throw DdsError("cannot create " + what);
      participant.Track(ros2_writer_, {}, what);
    }
  }

  struct Listener : eprosima::fastdds::dds::DataWriterListener {
    void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                const eprosima::fastdds::dds::PublicationMatchedStatus& info) override {
      matched.Change(info.last_subscription_handle, info.current_count_change);
    }
    MatchedEndpoints matched;
  };

  eprosima::fastdds::dds::Publisher* publisher_;
  std::string name_;
  const DiscoveryListener& discovery_;
  Listener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  // The ROS 2 twin (Profiles::Ros2Writer), where the profile set asks for one.
  eprosima::fastdds::dds::Publisher* ros2_publisher_ = nullptr;
  eprosima::fastdds::dds::DataWriter* ros2_writer_ = nullptr;
  bool ros2_failed_ = false;
};

/// Why a received sample is unusable, or nullopt. One overload per message type (validate.hpp).
template <class T>
using Validator = std::function<std::optional<std::string>(const T&)>;

/// kEvery: the handler sees every valid sample. kNewest: of the samples available at once only
/// the newest valid one (a clock tick: when a reader falls behind in realtime, old ticks are stale).
enum class Delivery { kEvery, kNewest };

/// A typed reader whose listener is a firewall: it drains every available sample, validates it,
/// checks it against the partition its writer publishes in (From::check: the id in the payload
/// must be that of the partition), hands valid ones to `on_sample` (which must be quick and must
/// not block) and counts and logs the rejected ones (the first few of each kind, then every
/// 1000th). No exception escapes it. Destroyed, it logs what it accepted from which partition and
/// what it rejected ("<topic>: accepted ... rejected ...").
template <class T, class PubSubT>
class Reader {
 public:
  using Handler = std::function<void(const T&)>;

  Reader(Participant& participant, const TopicInfo& topic, From<T> from, Validator<T> validate, Handler on_sample,
         Delivery delivery = Delivery::kEvery)
      : Reader(participant, topic, participant.GetTopic<PubSubT>(topic.name), std::move(from), std::move(validate),
               std::move(on_sample), delivery) {}

  /// A reader on `description` (the topic, or a filtered view of it: GetFilteredTopic) with the
  /// QoS of `topic`.
  Reader(Participant& participant, const TopicInfo& topic, eprosima::fastdds::dds::TopicDescription* description,
         From<T> from, Validator<T> validate, Handler on_sample, Delivery delivery = Delivery::kEvery)
      : subscriber_(participant.SubscriberFor(from.partitions)),
        listener_(topic.name, participant.discovery(), std::move(validate), std::move(from.check),
                  std::move(on_sample), delivery) {
    reader_ = subscriber_->create_datareader(description, participant.ReaderQos(topic.qos), &listener_);
    std::string partitions;
    for (const std::string& p : from.partitions) partitions += (partitions.empty() ? "" : ", ") + p;
    const std::string what = std::string("the reader on ") + description->get_name() + " in partitions " + partitions;
    if (reader_ == nullptr) {
      throw DdsError("cannot create " + what +
                     (participant.secure_subject().empty()
                          ? std::string()
                          : " (DDS-Security: do the permissions of " + participant.secure_subject() + " allow it?)"));
    }
    participant.Track(reader_, what);
  }
  ~Reader() {
    reader_->set_listener(nullptr);
    subscriber_->delete_datareader(reader_);
    listener_.Report();
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Number of matched writers.
  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus status;
    reader_->get_subscription_matched_status(status);
    return status.current_count;
  }
  /// Of the participants `names`, those none of whose writers is matched now (Writer::unmatched).
  std::vector<std::string> unmatched(const std::vector<std::string>& names) const {
    return listener_.writers.Unmatched(listener_.matched.Participants(), names);
  }
  /// Samples rejected: invalid, or not from the partition of their id.
  std::uint64_t rejected() const { return listener_.invalid.count() + listener_.forged.count(); }
  std::uint64_t forged() const { return listener_.forged.count(); }

 private:
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    Listener(std::string topic_name, const DiscoveryListener& writer_partitions, Validator<T> check,
             OriginCheck<T> origin_check, Handler handler, Delivery mode)
        : name(std::move(topic_name)),
          writers(writer_partitions),
          validate(std::move(check)),
          origin(std::move(origin_check)),
          on_sample(std::move(handler)),
          delivery(mode),
          invalid(name),
          forged(name + " (not from the partition of its id)") {}

    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      try {
        eprosima::fastdds::dds::SampleInfo info;
        bool have_newest = false;
        while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          // Who wrote it before what it says: a forged sample counts as forged, however it reads.
          const eprosima::fastrtps::rtps::GUID_t writer = eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle);
          const DiscoveryListener::Lookup found = writers.Find(writer, partition);
          if (origin) {
            if (found != DiscoveryListener::Lookup::kOne) {
              forged.Reject(found == DiscoveryListener::Lookup::kUnknown ? "from an unknown writer"
                                                                   : "from a writer not in exactly one partition");
              continue;
            }
            if (auto why = origin(sample, partition)) {
              forged.Reject(*why);
              continue;
            }
          }
          if (auto why = validate(sample)) {
            invalid.Reject(*why);
            continue;
          }
          Count(writer, found);
          if (delivery == Delivery::kNewest) {
            newest = sample;
            have_newest = true;
          } else {
            on_sample(sample);
          }
        }
        if (have_newest) on_sample(newest);
      } catch (const std::exception& e) {
        spdlog::error("{}: listener error: {}", name, e.what());
      } catch (...) {
        spdlog::error("{}: listener error", name);
      }
    }

    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& info) override {
      matched.Change(info.last_publication_handle, info.current_count_change);
    }

    void Count(const eprosima::fastrtps::rtps::GUID_t& writer, DiscoveryListener::Lookup found) {
      const char* label = nullptr;
      switch (found) {
        case DiscoveryListener::Lookup::kOne: break;
        case DiscoveryListener::Lookup::kNone: label = "(no partition)"; break;
        case DiscoveryListener::Lookup::kUnknown: label = "(unknown writer)"; break;
        case DiscoveryListener::Lookup::kSeveral: label = "(several partitions)"; break;
      }
      std::lock_guard<std::mutex> lock(stats_mutex);
      ++accepted_total;
      writers_seen.insert(writer);  // allocates for a new writer only
      auto it = label == nullptr ? accepted.find(partition) : accepted.find(label);
      if (it == accepted.end()) it = accepted.emplace(label == nullptr ? partition : std::string(label), 0).first;
      ++it->second;
    }

    void Report() {
      std::lock_guard<std::mutex> lock(stats_mutex);
      std::string from;
      for (const auto& [p, n] : accepted) from += (from.empty() ? ": " : ", ") + p + " " + std::to_string(n);
      spdlog::info("{}: accepted {} sample(s) from {} writer(s){}; rejected {} invalid, {} not from the partition of "
                   "their id", name, accepted_total, writers_seen.size(), from, invalid.count(), forged.count());
    }

    std::string name;
    const DiscoveryListener& writers;
    Validator<T> validate;
    OriginCheck<T> origin;
    Handler on_sample;
    Delivery delivery;
    T sample;  // reused: no allocation per sample for bounded types
    T newest;
    std::string partition;  // the writer's partition of the sample being handled (capacity reused)
    RejectionLog invalid;  // samples that fail validation
    RejectionLog forged;   // samples not from the partition of their id
    std::mutex stats_mutex;
    std::uint64_t accepted_total = 0;
    std::map<std::string, std::uint64_t, std::less<>> accepted;  // by the writer's partition
    std::set<eprosima::fastrtps::rtps::GUID_t> writers_seen;     // the writers accepted from
    MatchedEndpoints matched;
  };

  eprosima::fastdds::dds::Subscriber* subscriber_;
  Listener listener_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

/// Of peers known by two participant names each (`first[i]` or `second[i]`: a vehicle's
/// participant, or its DDS radio's own), the indices of those `endpoint` (a Writer or a Reader)
/// is matched with under neither name.
template <class Endpoint>
std::vector<std::size_t> UnmatchedUnderEither(const Endpoint& endpoint, const std::vector<std::string>& first,
                                              const std::vector<std::string>& second) {
  const std::vector<std::string> no_first = endpoint.unmatched(first);
  const std::vector<std::string> no_second = endpoint.unmatched(second);
  const auto in = [](const std::vector<std::string>& names, const std::string& name) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < first.size() && i < second.size(); ++i) {
    if (in(no_first, first[i]) && in(no_second, second[i])) out.push_back(i);
  }
  return out;
}

}  // namespace fleet::dds_edge
