#pragma once
/// Vehicle id → position in a fixed list of ids, in O(1): a table by id (ids are 16-bit, so at
/// most 64 Ki entries, sized to the largest id). The per-tick paths look ids up through it
/// instead of scanning the list (a scan per neighbour made a tick O(N²)).

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fleet::vehicle {

class VehicleIndex {
 public:
  VehicleIndex() = default;
  /// Throws std::invalid_argument when an id appears twice. Allocates here only.
  explicit VehicleIndex(const std::vector<std::uint16_t>& ids) : ids_(ids) {
    std::uint16_t largest = 0;
    for (const std::uint16_t id : ids_) largest = id > largest ? id : largest;
    slot_.assign(ids_.empty() ? 0 : static_cast<std::size_t>(largest) + 1, -1);
    for (std::size_t i = 0; i < ids_.size(); ++i) {
      if (slot_[ids_[i]] >= 0) throw std::invalid_argument("vehicle id " + std::to_string(ids_[i]) + " given twice");
      slot_[ids_[i]] = static_cast<int>(i);
    }
  }

  /// Position of `id` in the list, or -1 when it is not in it.
  int Of(std::uint16_t id) const { return id < slot_.size() ? slot_[id] : -1; }
  bool Contains(std::uint16_t id) const { return Of(id) >= 0; }
  std::size_t size() const { return ids_.size(); }
  const std::vector<std::uint16_t>& ids() const { return ids_; }

 private:
  std::vector<std::uint16_t> ids_;
  std::vector<int> slot_;  // by id
};

}  // namespace fleet::vehicle
