#include "idl/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include <cstdlib>
#include <memory>

namespace fleet::dds_edge {

namespace eds = eprosima::fastdds::dds;

bool SharedMemoryAllowed() {
  static const bool allowed = [] {
    const char* transport = std::getenv("FLEET_TRANSPORT");
    return transport != nullptr && std::string(transport) == "shm";
  }();
  return allowed;
}

Participant::Participant(int domain_id, const std::string& name, Transport transport) : domain_id_(domain_id) {
  eds::DomainParticipantQos qos = eds::PARTICIPANT_QOS_DEFAULT;
  qos.name(name);
  // UDPv4 only unless FLEET_TRANSPORT=shm (see participant.hpp).
  if (transport == Transport::kUdp || !SharedMemoryAllowed()) {
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  }
  participant_ = eds::DomainParticipantFactory::get_instance()->create_participant(domain_id, qos);
  if (participant_ == nullptr) {
    throw DdsError("cannot create a DDS participant on domain " + std::to_string(domain_id));
  }
  publisher_ = participant_->create_publisher(eds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(eds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    Destroy();
    throw DdsError("cannot create a publisher or subscriber on domain " + std::to_string(domain_id));
  }
}

Participant::~Participant() { Destroy(); }

void Participant::Destroy() {
  if (participant_ == nullptr) return;
  participant_->delete_contained_entities();
  eds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
}

}  // namespace fleet::dds_edge
