// Readiness by who matched (participant.hpp): MatchedEndpoints follows the matched-status
// callbacks, DiscoveryListener::Unmatched names the expected participants none of whose endpoints
// is matched. Fed directly, no network: a stranger's endpoint must not stand in for a peer's.

#include <string>
#include <vector>

#include <fastdds/rtps/attributes/RTPSParticipantAllocationAttributes.hpp>
#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <gtest/gtest.h>

#include "idl/transport/participant.hpp"

namespace {

using eprosima::fastrtps::rtps::GUID_t;
using eprosima::fastrtps::rtps::GuidPrefix_t;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using fleet::dds_edge::DiscoveryListener;
using fleet::dds_edge::MatchedEndpoints;

GuidPrefix_t Prefix(unsigned char n) {
  GuidPrefix_t prefix;
  prefix.value[11] = n;
  return prefix;
}

InstanceHandle_t Endpoint(unsigned char participant, unsigned char entity) {
  GUID_t guid;
  guid.guidPrefix = Prefix(participant);
  guid.entityId.value[2] = entity;
  return InstanceHandle_t(guid);
}

using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;

void Discover(DiscoveryListener& listener, unsigned char participant, const std::string& name,
              Status status = Status::DISCOVERED_PARTICIPANT) {
  eprosima::fastrtps::rtps::RTPSParticipantAllocationAttributes allocation;
  eprosima::fastrtps::rtps::ParticipantProxyData data(allocation);
  data.m_guid.guidPrefix = Prefix(participant);
  data.m_participantName = name;
  eprosima::fastrtps::rtps::ParticipantDiscoveryInfo info(data);
  info.status = status;
  listener.on_participant_discovery(nullptr, std::move(info));
}

TEST(MatchedEndpointsTest, OneEntryPerParticipantWhileAnyOfItsEndpointsIsMatched) {
  MatchedEndpoints matched;
  matched.Change(Endpoint(1, 1), +1);
  matched.Change(Endpoint(1, 2), +1);
  matched.Change(Endpoint(2, 1), +1);
  EXPECT_EQ(matched.Participants().size(), 2u);
  matched.Change(Endpoint(1, 1), -1);
  ASSERT_EQ(matched.Participants().size(), 2u);  // participant 1's second endpoint is still matched
  matched.Change(Endpoint(1, 2), -1);
  ASSERT_EQ(matched.Participants().size(), 1u);
  EXPECT_EQ(matched.Participants().front(), Prefix(2));
}

TEST(MatchedEndpointsTest, AStrangerWithTheSameRightsDoesNotStandInForAPeer) {
  DiscoveryListener discovery;
  Discover(discovery, 1, "vehicle1_radio");
  Discover(discovery, 2, "vehicle2_radio");
  Discover(discovery, 3, "intruder");
  MatchedEndpoints matched;
  matched.Change(Endpoint(1, 1), +1);
  matched.Change(Endpoint(3, 1), +1);  // two matches, as many as the peers: a count says ready
  const std::vector<std::string> peers{"vehicle1_radio", "vehicle2_radio"};
  EXPECT_EQ(discovery.Unmatched(matched.Participants(), peers), std::vector<std::string>{"vehicle2_radio"});
  matched.Change(Endpoint(2, 4), +1);
  EXPECT_TRUE(discovery.Unmatched(matched.Participants(), peers).empty());
  // A participant lost from discovery no longer counts, even before its endpoints unmatch.
  Discover(discovery, 2, "vehicle2_radio", Status::REMOVED_PARTICIPANT);
  EXPECT_EQ(discovery.Unmatched(matched.Participants(), peers), std::vector<std::string>{"vehicle2_radio"});
}

// A peer known by two names (its vehicle's participant, or its DDS radio's own) is matched under
// either; the intruder's match stands in for neither.
TEST(MatchedEndpointsTest, APeerMatchedUnderEitherOfItsNamesCounts) {
  struct FakeEndpoint {
    DiscoveryListener discovery;
    MatchedEndpoints matched;
    std::vector<std::string> unmatched(const std::vector<std::string>& names) const {
      return discovery.Unmatched(matched.Participants(), names);
    }
  } endpoint;
  Discover(endpoint.discovery, 1, "vehicle1");        // vehicle 1's radio shares its participant
  Discover(endpoint.discovery, 2, "vehicle2_radio");  // vehicle 2's has one of its own
  Discover(endpoint.discovery, 3, "vehicle3");
  Discover(endpoint.discovery, 4, "intruder");
  endpoint.matched.Change(Endpoint(1, 1), +1);
  endpoint.matched.Change(Endpoint(2, 1), +1);
  endpoint.matched.Change(Endpoint(4, 1), +1);
  const std::vector<std::string> vehicles{"vehicle1", "vehicle2", "vehicle3"};
  const std::vector<std::string> radios{"vehicle1_radio", "vehicle2_radio", "vehicle3_radio"};
  EXPECT_EQ(fleet::dds_edge::UnmatchedUnderEither(endpoint, vehicles, radios), std::vector<std::size_t>{2});
  endpoint.matched.Change(Endpoint(3, 1), +1);
  EXPECT_TRUE(fleet::dds_edge::UnmatchedUnderEither(endpoint, vehicles, radios).empty());
}

}  // namespace
