// The XML profiles (config/dds/fleet.xml) against the QoS the code set before they existed, and
// the errors a missing or malformed profile file gives.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>

#include "idl/transport/participant.hpp"
#include "idl/transport/profiles.hpp"
#include "idl/transport/ros2_names.hpp"
#include "fleet/status.h"
#include "fleet/statusPubSubTypes.h"

namespace fleet::dds_edge {
namespace {

namespace eds = eprosima::fastdds::dds;
namespace fs = std::filesystem;

constexpr int kTestDomain = 138;  // unit tests' own id (multi-process tests: 100–140, see tests/multiprocess)

// The QoS the code built before the profiles (topics.cpp until issue 8, with the lockstep topics
// best effort since then): an independent statement of the values the default profile set must
// reproduce exactly.
template <class Qos>
void LegacyApply(QosKind kind, Qos& qos) {
  switch (kind) {
    case QosKind::kPlan:
      qos.reliability().kind = eds::RELIABLE_RELIABILITY_QOS;
      qos.durability().kind = eds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = eds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = 1;
      break;
    case QosKind::kLockstep:
      qos.reliability().kind = eds::BEST_EFFORT_RELIABILITY_QOS;
      qos.durability().kind = eds::VOLATILE_DURABILITY_QOS;
      qos.history().kind = eds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = 16;
      break;
    case QosKind::kCoordination:
      qos.reliability().kind = eds::BEST_EFFORT_RELIABILITY_QOS;
      qos.durability().kind = eds::VOLATILE_DURABILITY_QOS;
      qos.history().kind = eds::KEEP_LAST_HISTORY_QOS;
      qos.history().depth = 16;
      break;
    case QosKind::kRecord:
      qos.reliability().kind = eds::RELIABLE_RELIABILITY_QOS;
      qos.durability().kind = eds::VOLATILE_DURABILITY_QOS;
      qos.history().kind = eds::KEEP_ALL_HISTORY_QOS;
      qos.resource_limits().max_instances = 512;
      qos.resource_limits().max_samples_per_instance = 20000;
      qos.resource_limits().max_samples = 512 * 20000;
      break;
    case QosKind::kCommand:
      qos.reliability().kind = eds::RELIABLE_RELIABILITY_QOS;
      qos.durability().kind = eds::TRANSIENT_LOCAL_DURABILITY_QOS;
      qos.history().kind = eds::KEEP_ALL_HISTORY_QOS;
      break;
  }
  if (qos.history().kind == eds::KEEP_LAST_HISTORY_QOS) {
    qos.resource_limits().max_instances = 300;
    qos.resource_limits().max_samples_per_instance = qos.history().depth;
    qos.resource_limits().max_samples = 300 * qos.history().depth;
  }
  qos.data_sharing().off();
}

eds::DataWriterQos LegacyWriterQos(QosKind kind) {
  eds::DataWriterQos qos = eds::DATAWRITER_QOS_DEFAULT;
  LegacyApply(kind, qos);
  if (kind == QosKind::kRecord) {
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5, 0);
  }
  return qos;
}

eds::DataReaderQos LegacyReaderQos(QosKind kind) {
  eds::DataReaderQos qos = eds::DATAREADER_QOS_DEFAULT;
  LegacyApply(kind, qos);
  return qos;
}

constexpr QosKind kKinds[] = {QosKind::kPlan, QosKind::kLockstep, QosKind::kCoordination, QosKind::kRecord,
                              QosKind::kCommand};

std::string WriteTemp(const std::string& name, const std::string& text) {
  const fs::path path = fs::temp_directory_path() / ("fleet_profiles_test_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path.string();
}

std::string ErrorOf(const ProfileSource& source) {
  try {
    Profiles profiles(source);
  } catch (const DdsError& e) {
    return e.what();
  }
  return "";
}

TEST(Profiles, DefaultSetReproducesTheBuiltInQos) {
  Participant participant(kTestDomain, "profiles_test");
  for (const QosKind kind : kKinds) {
    SCOPED_TRACE(ProfileRole(kind));
    EXPECT_TRUE(participant.WriterQos(kind) == LegacyWriterQos(kind));
    eds::DataReaderQos reader = participant.ReaderQos(kind);
    if (kind == QosKind::kCoordination) {
      // The one addition: the coordination readers share a multicast group (send once).
      ASSERT_EQ(reader.endpoint().multicast_locator_list.size(), 1u);
      const auto& locator = *reader.endpoint().multicast_locator_list.begin();
      EXPECT_EQ(locator.port, 7400u + 250u * kTestDomain + 1u);
      EXPECT_TRUE(eprosima::fastrtps::rtps::IPLocator::isMulticast(locator));
      reader.endpoint().multicast_locator_list.clear();
    }
    EXPECT_TRUE(reader == LegacyReaderQos(kind));
  }
}

TEST(Profiles, DefaultParticipantIsUdpOnly) {
  const Profiles& profiles = Profiles::Process();
  for (const ParticipantRole role : {ParticipantRole::kMain, ParticipantRole::kRadio}) {
    eds::DomainParticipantQos qos;
    ASSERT_EQ(eds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                  profiles.Participant(role), qos), ReturnCode_t::RETCODE_OK);
    EXPECT_FALSE(qos.transport().use_builtin_transports);
    ASSERT_EQ(qos.transport().user_transports.size(), 1u);
    const auto* udp = dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(
        qos.transport().user_transports[0].get());
    ASSERT_NE(udp, nullptr);
    EXPECT_TRUE(*udp == eprosima::fastdds::rtps::UDPv4TransportDescriptor());
    // Everything else as PARTICIPANT_QOS_DEFAULT.
    eds::DomainParticipantQos legacy = eds::PARTICIPANT_QOS_DEFAULT;
    legacy.transport() = qos.transport();
    EXPECT_TRUE(qos == legacy);
  }
}

// The radio shares the vehicle's participant unless its profile differs: in the default set the
// two profiles are the same UDP participant; the shm set puts only the main one on shared memory.
TEST(Profiles, RadioNeedsItsOwnParticipantOnlyWhereItsProfileDiffers) {
  EXPECT_FALSE(Profiles::Process().RadioNeedsOwnParticipant());
  EXPECT_TRUE(Profiles(ProfileSource{Profiles::Process().source().file, "shm"}).RadioNeedsOwnParticipant());
}

TEST(Profiles, ShmSetOverridesTheMainParticipantAndLockstepOnly) {
  Profiles profiles(ProfileSource{Profiles::Process().source().file, "shm"});
  EXPECT_EQ(profiles.Participant(ParticipantRole::kMain), "shm.participant");
  EXPECT_EQ(profiles.Participant(ParticipantRole::kRadio), "radio");
  for (const QosKind kind : kKinds) {
    const std::string expected = kind == QosKind::kLockstep ? "shm.lockstep" : ProfileRole(kind);
    EXPECT_EQ(profiles.Writer(kind), expected);
    EXPECT_EQ(profiles.Reader(kind), expected);
  }
  Participant participant(kTestDomain, "profiles_test");
  eds::DataWriterQos writer;
  ASSERT_EQ(participant.publisher()->get_datawriter_qos_from_profile("shm.lockstep", writer), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(writer.data_sharing().kind(), eds::OFF);
  EXPECT_TRUE(writer == LegacyWriterQos(QosKind::kLockstep));  // the set changes the transport only
  eds::DomainParticipantQos qos;
  ASSERT_EQ(eds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile("shm.participant", qos),
            ReturnCode_t::RETCODE_OK);
  EXPECT_TRUE(qos.transport().use_builtin_transports);
}

TEST(Profiles, Ros2SetAddsRos2WritersAndChangesNothingElse) {
  EXPECT_FALSE(Profiles::Process().Ros2Writer().has_value());  // the default set: no ROS 2 names
  EXPECT_FALSE(Profiles(ProfileSource{Profiles::Process().source().file, "shm"}).Ros2Writer().has_value());
  Profiles profiles(ProfileSource{Profiles::Process().source().file, "ros2"});
  ASSERT_EQ(profiles.Ros2Writer(), std::optional<std::string>("ros2.ros2_writer"));
  EXPECT_EQ(profiles.Participant(ParticipantRole::kMain), "participant");
  for (const QosKind kind : kKinds) {
    EXPECT_EQ(profiles.Writer(kind), ProfileRole(kind));
    EXPECT_EQ(profiles.Reader(kind), ProfileRole(kind));
  }
  Participant participant(kTestDomain, "profiles_test");
  eds::DataWriterQos writer;
  ASSERT_EQ(participant.publisher()->get_datawriter_qos_from_profile("ros2.ros2_writer", writer),
            ReturnCode_t::RETCODE_OK);
  // Reliable (readers of either reliability match), KEEP_LAST (a slow ROS 2 reader never blocks the fleet).
  EXPECT_EQ(writer.reliability().kind, eds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(writer.history().kind, eds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(writer.history().depth, 10);
  EXPECT_EQ(writer.durability().kind, eds::TRANSIENT_LOCAL_DURABILITY_QOS);
}

TEST(Ros2Names, TopicsAndTypesAreNamedAsRmwFastrtpsNamesThem) {
  EXPECT_EQ(Ros2TopicName("fleet/sim_truth"), "rt/fleet/sim_truth");
  EXPECT_EQ(Ros2TypeName("fleet::VehicleStatus"), "fleet_msgs::msg::dds_::VehicleStatus_");
  EXPECT_EQ(Ros2TypeName("Bare"), "fleet_msgs::msg::dds_::Bare_");
  Ros2TypeSupport<fleet::EventPubSubType> event;
  EXPECT_STREQ(event.getName(), "fleet_msgs::msg::dds_::Event_");
  Ros2TypeSupport<fleet::VehicleStatusPubSubType> status;  // keyed in the IDL; ROS 2 messages have no key
  EXPECT_TRUE(fleet::VehicleStatusPubSubType().m_isGetKeyDefined);
  EXPECT_FALSE(status.m_isGetKeyDefined);
}

TEST(Profiles, MissingFileIsNamed) {
  const std::string file = "/nonexistent/fleet_profiles.xml";
  const std::string error = ErrorOf(ProfileSource{file, ""});
  EXPECT_NE(error.find(file), std::string::npos) << error;
  EXPECT_NE(error.find("does not exist"), std::string::npos) << error;
}

TEST(Profiles, MalformedFileIsNamed) {
  const std::string file = WriteTemp("malformed.xml", "<?xml version=\"1.0\"?>\n<dds><profiles>\n"
                                                      "  <participant profile_name=\"broken\"><rtps>\n");
  const std::string error = ErrorOf(ProfileSource{file, ""});
  std::remove(file.c_str());
  EXPECT_NE(error.find(file), std::string::npos) << error;
  EXPECT_NE(error.find("not a valid Fast DDS XML profile file"), std::string::npos) << error;
}

TEST(Profiles, NotXmlAtAllIsNamed) {
  const std::string file = WriteTemp("garbage.xml", "transport: shm\nthis is not XML\n");
  const std::string error = ErrorOf(ProfileSource{file, ""});
  std::remove(file.c_str());
  EXPECT_NE(error.find(file), std::string::npos) << error;
}

TEST(Profiles, UnknownSetIsNamed) {
  const std::string file = Profiles::Process().source().file;
  const std::string error = ErrorOf(ProfileSource{file, "nosuchset"});
  EXPECT_NE(error.find(file), std::string::npos) << error;
  EXPECT_NE(error.find("'nosuchset'"), std::string::npos) << error;
}

TEST(Profiles, EnvironmentSelectsFileAndSet) {
  ::setenv("FLEET_DDS_PROFILES_FILE", "/some/where.xml", 1);
  ::setenv("FLEET_DDS_PROFILE", "shm", 1);
  ProfileSource source = ResolveProfileSource();
  EXPECT_EQ(source.file, "/some/where.xml");
  EXPECT_EQ(source.set, "shm");
  ::unsetenv("FLEET_DDS_PROFILE");
  ::setenv("FLEET_TRANSPORT", "shm", 1);  // the older switch
  EXPECT_EQ(ResolveProfileSource().set, "shm");
  ::setenv("FLEET_TRANSPORT", "udp", 1);
  EXPECT_EQ(ResolveProfileSource().set, "");
  ::unsetenv("FLEET_TRANSPORT");
  ::unsetenv("FLEET_DDS_PROFILES_FILE");
  source = ResolveProfileSource();  // beside the build's bin/ (build/config/dds), or the source tree
  EXPECT_EQ(fs::path(source.file).filename(), "fleet.xml");
  EXPECT_TRUE(fs::is_regular_file(source.file));
}

}  // namespace
}  // namespace fleet::dds_edge
