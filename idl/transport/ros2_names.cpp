#include "idl/transport/ros2_names.hpp"

namespace fleet::dds_edge {

std::string Ros2TopicName(std::string_view name) { return "rt/" + std::string(name); }

std::string Ros2TypeName(std::string_view idl_type_name) {
  const std::size_t scope = idl_type_name.rfind("::");
  const std::string_view bare = scope == std::string_view::npos ? idl_type_name : idl_type_name.substr(scope + 2);
  return std::string(kRos2Package) + "::msg::dds_::" + std::string(bare) + "_";
}

}  // namespace fleet::dds_edge
