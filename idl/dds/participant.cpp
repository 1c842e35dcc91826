#include "idl/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace fleet::dds_edge {

namespace eds = eprosima::fastdds::dds;

namespace {

// The default port mapping's user-traffic multicast port (RTPS: PB + DG · domain + d2).
constexpr std::uint32_t kPortBase = 7400;
constexpr std::uint32_t kDomainGain = 250;
constexpr std::uint32_t kUserMulticastOffset = 1;

}  // namespace

Participant::Participant(int domain_id, const std::string& name, ParticipantRole role)
    : domain_id_(domain_id), profiles_(Profiles::Process()) {
  auto* factory = eds::DomainParticipantFactory::get_instance();
  const std::string profile = profiles_.Participant(role);
  eds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(profiles_.source().file + ": cannot use participant profile " + profile);
  }
  qos.name(name);
  participant_ = factory->create_participant(domain_id, qos);
  if (participant_ == nullptr) {
    throw DdsError("cannot create a DDS participant on domain " + std::to_string(domain_id) + " from profile " +
                   profile + " (" + profiles_.Describe() + ")");
  }
  spdlog::debug("DDS participant {} on domain {}: profile {} of {}", name, domain_id, profile, profiles_.Describe());
  publisher_ = participant_->create_publisher(eds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(eds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    Destroy();
    throw DdsError("cannot create a publisher or subscriber on domain " + std::to_string(domain_id));
  }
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
  participant_->delete_contained_entities();
  eds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
}

}  // namespace fleet::dds_edge
