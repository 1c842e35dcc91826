// ros2_probe: what a ROS 2 tool sees of the fleet, without ROS 2 (not installable here). It does
// what `ros2 topic list -t` and rosbag2 do with rmw_fastrtps: it finds the topics through DDS
// discovery, keeps those that are ROS 2 topics (rt/...), subscribes to each with the type name the
// writer announced and ROS 2's default QoS (RELIABLE, VOLATILE, KEEP_LAST 10, the default
// partition, no key) or, with --qos adaptive, as rosbag2 and `ros2 topic echo` do: reliability and
// durability those the writers offer (a TRANSIENT_LOCAL writer's past samples are then received
// too), and records the raw CDR into an MCAP file as rosbag2 does (schema
// "ros2msg": the type's full .msg definition from fleet_msgs; message encoding "cdr"). Plain
// Fast DDS: none of the fleet's transport code, so that it checks the names, not repeats them.
//
// Usage: ros2_probe --domain D --schemas DIR --out FILE.mcap [--qos default|adaptive]
// (until SIGINT/SIGTERM; prints
// "ros2_probe: ready" once listening, then on exit the topics seen, one "NAME [TYPE] N" a line)
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "simulator/mcap/mcap_writer.hpp"

namespace eds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

std::atomic<bool> g_stop{false};

/// Any type under a given name: the sample is its serialized payload, encapsulation included.
class RawType : public eds::TopicDataType {
 public:
  explicit RawType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = 1 << 22;  // the largest sample taken; the reader's memory is dynamic
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const auto& bytes = *static_cast<std::vector<unsigned char>*>(data);
    if (payload->max_size < bytes.size()) return false;
    std::copy(bytes.begin(), bytes.end(), payload->data);
    payload->length = static_cast<std::uint32_t>(bytes.size());
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    static_cast<std::vector<unsigned char>*>(data)->assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<std::uint32_t>(static_cast<std::vector<unsigned char>*>(data)->size()); };
  }
  void* createData() override { return new std::vector<unsigned char>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<unsigned char>*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
};

struct Found {
  std::string topic, type;
  bool reliable = false, durable = false;  // what the writer offers
};

/// Collects the ROS 2 topics writers announce (entities are made in the main loop, not here).
class Discovery : public eds::DomainParticipantListener {
 public:
  void on_publisher_discovery(eds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    const std::string topic = info.info.topicName().to_string();
    if (topic.rfind("rt/", 0) != 0) return;
    std::lock_guard<std::mutex> lock(mutex);
    const auto& qos = info.info.m_qos;
    found.push_back({topic, info.info.typeName().to_string(),
                     qos.m_reliability.kind == eds::RELIABLE_RELIABILITY_QOS,
                     qos.m_durability.kind >= eds::TRANSIENT_LOCAL_DURABILITY_QOS});
  }
  std::mutex mutex;
  std::vector<Found> found;
};

/// The MCAP file, written from the readers' listener threads.
struct Recording {
  explicit Recording(const std::string& path) : mcap(path) {}
  std::mutex mutex;
  fleet::recording::McapWriter mcap;
};

class TopicReader : public eds::DataReaderListener {
 public:
  TopicReader(Recording& recording, std::uint16_t channel) : recording_(recording), channel_(channel) {}
  void on_data_available(eds::DataReader* reader) override {
    eds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::uint64_t t = static_cast<std::uint64_t>(info.source_timestamp.to_ns());
      std::lock_guard<std::mutex> lock(recording_.mutex);
      recording_.mcap.Write(channel_, t, t, sample_.data(), sample_.size());
      ++count;
    }
  }
  std::atomic<std::uint64_t> count{0};

 private:
  Recording& recording_;
  std::uint16_t channel_;
  std::vector<unsigned char> sample_;
};

/// "fleet_msgs::msg::dds_::SimTruth_" -> ("fleet_msgs/msg/SimTruth", "SimTruth"); empty when not a ROS 2 type name.
std::pair<std::string, std::string> Ros2MessageName(const std::string& type) {
  const std::string marker = "::msg::dds_::";
  const auto at = type.find(marker);
  if (at == std::string::npos || type.empty() || type.back() != '_') return {};
  const std::string bare = type.substr(at + marker.size(), type.size() - at - marker.size() - 1);
  return {type.substr(0, at) + "/msg/" + bare, bare};
}

}  // namespace

int main(int argc, char** argv) {
  int domain = -1;
  std::string schemas, out, qos_mode = "default";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--domain") domain = std::stoi(argv[i + 1]);
    else if (flag == "--schemas") schemas = argv[i + 1];
    else if (flag == "--out") out = argv[i + 1];
    else if (flag == "--qos") qos_mode = argv[i + 1];
  }
  if (domain < 0 || schemas.empty() || out.empty() || (qos_mode != "default" && qos_mode != "adaptive")) {
    std::cerr << "usage: ros2_probe --domain D --schemas DIR --out FILE.mcap [--qos default|adaptive]\n";
    return 64;
  }
  std::signal(SIGINT, [](int) { g_stop = true; });
  std::signal(SIGTERM, [](int) { g_stop = true; });

  Recording recording(out);
  Discovery discovery;
  auto* factory = eds::DomainParticipantFactory::get_instance();
  eds::DomainParticipantQos participant_qos = eds::PARTICIPANT_QOS_DEFAULT;
  participant_qos.name("ros2_probe");
  eds::DomainParticipant* participant =
      factory->create_participant(domain, participant_qos, &discovery, eds::StatusMask::none());
  if (participant == nullptr) {
    std::cerr << "ros2_probe: cannot create a participant on domain " << domain << "\n";
    return 1;
  }
  eds::Subscriber* subscriber = participant->create_subscriber(eds::SUBSCRIBER_QOS_DEFAULT);
  // rmw_qos_profile_default.
  eds::DataReaderQos reader_qos = eds::DATAREADER_QOS_DEFAULT;
  reader_qos.reliability().kind = eds::RELIABLE_RELIABILITY_QOS;
  reader_qos.durability().kind = eds::VOLATILE_DURABILITY_QOS;
  reader_qos.history().kind = eds::KEEP_LAST_HISTORY_QOS;
  reader_qos.history().depth = 10;
  reader_qos.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;

  struct Subscription {
    std::string type;
    std::unique_ptr<TopicReader> listener;
    eds::DataReader* reader = nullptr;
  };
  std::map<std::string, Subscription> subscriptions;  // by DDS topic name
  std::cout << "ros2_probe: ready" << std::endl;
  int status = 0;
  while (!g_stop) {
    std::vector<Found> found;
    {
      std::lock_guard<std::mutex> lock(discovery.mutex);
      found.swap(discovery.found);
    }
    for (const Found& f : found) {
      if (subscriptions.count(f.topic) != 0) {
        if (subscriptions[f.topic].type != f.type) {
          std::cerr << "ros2_probe: " << f.topic << " announced as " << f.type << " and as "
                    << subscriptions[f.topic].type << "\n";
          status = 1;
        }
        continue;
      }
      const auto [schema_name, bare] = Ros2MessageName(f.type);
      if (schema_name.empty()) {
        std::cerr << "ros2_probe: " << f.topic << " has type " << f.type << ", not a ROS 2 message type\n";
        status = 1;
        subscriptions[f.topic].type = f.type;
        continue;
      }
      std::ifstream schema_file(schemas + "/" + bare + ".ros2msg");
      std::stringstream schema;
      schema << schema_file.rdbuf();
      if (!schema_file) {
        std::cerr << "ros2_probe: " << f.topic << ": no definition " << schemas << "/" << bare << ".ros2msg\n";
        status = 1;
        subscriptions[f.topic].type = f.type;
        continue;
      }
      eds::TypeSupport type(new RawType(f.type));
      type.register_type(participant);
      eds::Topic* topic = participant->create_topic(f.topic, f.type, eds::TOPIC_QOS_DEFAULT);
      Subscription& s = subscriptions[f.topic];
      s.type = f.type;
      std::uint16_t channel = 0;
      {
        std::lock_guard<std::mutex> lock(recording.mutex);
        channel = recording.mcap.AddChannel(recording.mcap.AddSchema(schema_name, "ros2msg", schema.str()),
                                            "/" + f.topic.substr(3), "cdr");
      }
      s.listener = std::make_unique<TopicReader>(recording, channel);
      eds::DataReaderQos qos = reader_qos;
      if (qos_mode == "adaptive") {
        qos.reliability().kind = f.reliable ? eds::RELIABLE_RELIABILITY_QOS : eds::BEST_EFFORT_RELIABILITY_QOS;
        qos.durability().kind = f.durable ? eds::TRANSIENT_LOCAL_DURABILITY_QOS : eds::VOLATILE_DURABILITY_QOS;
      }
      s.reader = topic == nullptr ? nullptr : subscriber->create_datareader(topic, qos, s.listener.get());
      if (s.reader == nullptr) {
        std::cerr << "ros2_probe: cannot subscribe to " << f.topic << " [" << f.type << "]\n";
        status = 1;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (auto& [name, s] : subscriptions) {
    if (s.reader != nullptr) s.reader->set_listener(nullptr);
  }
  for (const auto& [name, s] : subscriptions) {
    const auto [schema_name, bare] = Ros2MessageName(s.type);
    std::cout << "/" << name.substr(3) << " [" << (schema_name.empty() ? s.type : schema_name) << "] "
              << (s.listener ? s.listener->count.load() : 0) << "\n";
  }
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  recording.mcap.Close();
  return status;
}
