#pragma once
/// How ROS 2 (rmw_fastrtps) names what the fleet publishes, for the profile sets that also publish
/// the fleet under ROS 2 names (profiles.hpp, Profiles::Ros2Writer; docs/ros2.md).
///
/// A ROS 2 topic /a/b is the DDS topic rt/a/b; a ROS 2 message pkg/msg/X is the DDS type
/// pkg::msg::dds_::X_, without a key (ROS 2 messages have none, and Fast DDS matches a keyed
/// writer only with keyed readers). The message layouts are the .msg files generated from the IDL
/// (idl/ros2/idl_to_msg.py: the package fleet_msgs), which serialize to the same CDR.

#include <string>
#include <string_view>

namespace fleet::dds_edge {

/// The ROS 2 package of the fleet's messages.
inline constexpr std::string_view kRos2Package = "fleet_msgs";

/// "rt/" + name: the DDS topic of the ROS 2 topic "/" + name.
std::string Ros2TopicName(std::string_view name);

/// The ROS 2 DDS type name of an IDL type: "fleet::VehicleStatus" -> "fleet_msgs::msg::dds_::VehicleStatus_"
/// (the module path is replaced by the package; the IDL has one module).
std::string Ros2TypeName(std::string_view idl_type_name);

/// The generated type support PubSubT under its ROS 2 name and without a key: the same CDR.
template <class PubSubT>
class Ros2TypeSupport : public PubSubT {
 public:
  Ros2TypeSupport() {
    this->setName(Ros2TypeName(this->getName()).c_str());
    this->m_isGetKeyDefined = false;
  }
};

}  // namespace fleet::dds_edge
