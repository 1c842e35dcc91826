#pragma once
/// The error every DDS-edge set-up failure throws (participant, profiles, entities).

#include <stdexcept>

namespace fleet::dds_edge {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace fleet::dds_edge
