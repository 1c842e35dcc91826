// Where a DDS radio lives (vehicle/dds/dds_radio.hpp): on the vehicle's participant in realtime with
// the shipped profiles, on one of its own in lockstep (it waits inside the tick handler). The shm
// set's own participant: profiles_test (Profiles::RadioNeedsOwnParticipant).
#include "vehicle/dds/dds_radio.hpp"

#include <cstdlib>

#include <gtest/gtest.h>

namespace fleet::vehicle {
namespace {

TEST(DdsRadioTest, SharesTheVehiclesParticipantOnlyInRealtimeWithTheDefaultProfiles) {
  ASSERT_EQ(std::getenv("FLEET_DDS_PROFILE"), nullptr);  // the default set
  EXPECT_FALSE(DdsRadioHasOwnParticipant(false));
  EXPECT_TRUE(DdsRadioHasOwnParticipant(true));
}

}  // namespace
}  // namespace fleet::vehicle
