#pragma once
/// One DomainParticipant per process, and typed writers and readers on it.
///
/// RAII throughout: a Writer or Reader deletes its entity when destroyed, the Participant deletes
/// whatever is left and then itself, also after a partial initialisation failure. Declare the
/// Participant before the Writers and Readers that use it so it is destroyed last.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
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

#include "idl/dds/dds_error.hpp"
#include "idl/dds/profiles.hpp"
#include "idl/dds/rejection_log.hpp"
#include "idl/dds/topics.hpp"

namespace fleet::dds_edge {

/// Transports and QoS come from the process's XML profiles (profiles.hpp, config/dds/fleet.xml).
/// The default set is UDPv4 only with data-sharing off: Fast DDS's shared-memory transport and
/// data-sharing lock interprocess mutexes in shared memory, and a vehicle killed (SIGKILL) inside
/// such a section stalled the simulator ("Interprocess mutex timeout ... owner died without
/// unlocking?") and its peers for seconds; a dead process must never take others down. The set
/// "shm" opts into shared memory and data-sharing (about 20 % faster lockstep, see README) for
/// runs where no process is killed; the radio participant stays on UDP even then.
class Participant {
 public:
  /// Creates the participant (named `name` in discovery) on `domain_id` from the profile of
  /// `role`. Throws DdsError (also when the profile file is missing or malformed).
  Participant(int domain_id, const std::string& name, ParticipantRole role = ParticipantRole::kMain);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// The topic `name` for type PubSubT, registering the type and creating the topic once.
  template <class PubSubT>
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = topics_.find(name); it != topics_.end()) return it->second;
    eprosima::fastdds::dds::TypeSupport type(new PubSubT());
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

  /// A content-filtered view `name` of the topic `topic` (DDS-SQL `expression` with %n
  /// `parameters`; an empty expression passes everything), created once; the participant deletes
  /// it. Fast DDS evaluates it on the writer side for unicast readers, on the reader side for
  /// multicast ones, before the listener either way. Throws DdsError.
  template <class PubSubT>
  eprosima::fastdds::dds::ContentFilteredTopic* GetFilteredTopic(const std::string& name, const TopicInfo& topic,
                                                                 const std::string& expression,
                                                                 const std::vector<std::string>& parameters) {
    auto* related = GetTopic<PubSubT>(topic.name);
    std::lock_guard<std::mutex> lock(mutex_);
    auto* filtered = participant_->create_contentfilteredtopic(name, related, expression, parameters);
    if (filtered == nullptr) throw DdsError("cannot create the filtered topic " + name + " on " + topic.name);
    return filtered;
  }

  /// The QoS of a topic kind's writers and readers, from its profile. A reader's multicast
  /// locator with port 0 gets this domain's user multicast port. Throws DdsError.
  eprosima::fastdds::dds::DataWriterQos WriterQos(QosKind kind) const;
  eprosima::fastdds::dds::DataReaderQos ReaderQos(QosKind kind) const;

  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  int domain_id() const { return domain_id_; }

 private:
  void Destroy();

  int domain_id_;
  const Profiles& profiles_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

/// A typed writer. Write() logs a failure with the topic name and returns false.
template <class T, class PubSubT>
class Writer {
 public:
  Writer(Participant& participant, const TopicInfo& topic) : participant_(participant), name_(topic.name) {
    writer_ = participant.publisher()->create_datawriter(participant.GetTopic<PubSubT>(topic.name),
                                                         participant.WriterQos(topic.qos));
    if (writer_ == nullptr) throw DdsError(std::string("cannot create a writer on ") + topic.name);
  }
  ~Writer() { participant_.publisher()->delete_datawriter(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  bool Write(const T& sample) {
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
  Participant& participant_;
  std::string name_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

/// Why a received sample is unusable, or nullopt. One overload per message type (validate.hpp).
template <class T>
using Validator = std::function<std::optional<std::string>(const T&)>;

/// kEvery: the handler sees every valid sample. kNewest: of the samples available at once only
/// the newest valid one (a clock tick: when a reader falls behind in realtime, old ticks are stale).
enum class Delivery { kEvery, kNewest };

/// A typed reader whose listener is a firewall: it drains every available sample, validates it,
/// hands valid ones to `on_sample` (which must be quick and must not block) and counts and logs
/// invalid ones (the first few, then every 1000th). No exception escapes it.
template <class T, class PubSubT>
class Reader {
 public:
  using Handler = std::function<void(const T&)>;

  Reader(Participant& participant, const TopicInfo& topic, Validator<T> validate, Handler on_sample,
         Delivery delivery = Delivery::kEvery)
      : Reader(participant, topic, participant.GetTopic<PubSubT>(topic.name), std::move(validate), std::move(on_sample),
               delivery) {}

  /// A reader on `description` (the topic, or a filtered view of it: GetFilteredTopic) with the
  /// QoS of `topic`.
  Reader(Participant& participant, const TopicInfo& topic, eprosima::fastdds::dds::TopicDescription* description,
         Validator<T> validate, Handler on_sample, Delivery delivery = Delivery::kEvery)
      : participant_(participant), listener_(topic.name, std::move(validate), std::move(on_sample), delivery) {
    reader_ = participant.subscriber()->create_datareader(description, participant.ReaderQos(topic.qos), &listener_);
    if (reader_ == nullptr) throw DdsError(std::string("cannot create a reader on ") + description->get_name());
  }
  ~Reader() {
    reader_->set_listener(nullptr);
    participant_.subscriber()->delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Number of matched writers.
  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus status;
    reader_->get_subscription_matched_status(status);
    return status.current_count;
  }
  std::uint64_t rejected() const { return listener_.rejections.count(); }

 private:
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    Listener(std::string topic_name, Validator<T> check, Handler handler, Delivery mode)
        : name(topic_name), validate(std::move(check)), on_sample(std::move(handler)), delivery(mode),
          rejections(std::move(topic_name)) {}

    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      try {
        eprosima::fastdds::dds::SampleInfo info;
        bool have_newest = false;
        while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          if (auto why = validate(sample)) {
            rejections.Reject(*why);
            continue;
          }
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

    std::string name;
    Validator<T> validate;
    Handler on_sample;
    Delivery delivery;
    T sample;  // reused: no allocation per sample for bounded types
    T newest;
    RejectionLog rejections;
  };

  Participant& participant_;
  Listener listener_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace fleet::dds_edge
