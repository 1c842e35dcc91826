#include "vehicle/core/neighbour_table.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace fleet::vehicle {

namespace {

// neighbor_timeout / dt_ctrl is meant as a whole number of ticks most of the time (0.5 / 0.01);
// absorb its rounding so that 0.5 s is 50 ticks, not 49.
constexpr double kTickRounding = 1e-9;

}  // namespace

NeighbourTable::NeighbourTable(std::vector<std::uint16_t> sender_ids, double dt_ctrl,
                               double neighbor_timeout, std::size_t max_pending,
                               AgeCompensation compensation)
    : sender_ids_(std::move(sender_ids)),
      dt_ctrl_(dt_ctrl),
      timeout_ticks_(0),
      max_pending_(max_pending),
      compensation_(compensation) {
  if (!std::isfinite(dt_ctrl_) || dt_ctrl_ <= 0.0) {
    throw std::invalid_argument("NeighbourTable: dt_ctrl = " + std::to_string(dt_ctrl_) +
                                " (must be finite and > 0)");
  }
  if (!std::isfinite(neighbor_timeout) || neighbor_timeout <= 0.0) {
    throw std::invalid_argument("NeighbourTable: neighbor_timeout = " +
                                std::to_string(neighbor_timeout) + " (must be finite and > 0)");
  }
  if (max_pending_ == 0) throw std::invalid_argument("NeighbourTable: max_pending = 0 (must be >= 1)");
  for (std::size_t i = 0; i < sender_ids_.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (sender_ids_[i] == sender_ids_[j]) {
        throw std::invalid_argument("NeighbourTable: sender id " + std::to_string(sender_ids_[i]) +
                                    " given twice");
      }
    }
  }
  index_ = VehicleIndex(sender_ids_);
  timeout_ticks_ = static_cast<std::uint64_t>(std::floor(neighbor_timeout / dt_ctrl_ + kTickRounding));
  senders_.resize(sender_ids_.size());
  pending_.resize(sender_ids_.size() * max_pending_);
  fresh_gammas_.resize(sender_ids_.size());
  fresh_ids_.resize(sender_ids_.size());
}

RecordStatus NeighbourTable::Record(std::uint16_t from, double gamma, double gamma_dot,
                                    std::uint64_t stamp_tick, std::uint64_t usable_tick) {
  const int index = IndexOf(from);
  if (index < 0) return RecordStatus::kUnknownSender;
  if (!std::isfinite(gamma)) return RecordStatus::kNotFinite;
  Sender& sender = senders_[static_cast<std::size_t>(index)];
  Sample* queue = &pending_[static_cast<std::size_t>(index) * max_pending_];
  if (sender.has_latest && sender.latest.stamp_tick == stamp_tick) return RecordStatus::kDuplicate;
  for (std::size_t q = 0; q < sender.pending_count; ++q) {
    if (queue[q].stamp_tick == stamp_tick) return RecordStatus::kDuplicate;
  }
  if (sender.pending_count == max_pending_) return RecordStatus::kQueueFull;
  queue[sender.pending_count++] = Sample{gamma, gamma_dot, stamp_tick, usable_tick};
  return RecordStatus::kOk;
}

GammaSpan NeighbourTable::Fresh(std::uint64_t tick) {
  fresh_count_ = 0;
  for (std::size_t i = 0; i < senders_.size(); ++i) {
    Sender& sender = senders_[i];
    Sample* queue = &pending_[i * max_pending_];
    // Promote the samples that became usable; the queue is unordered (the delay may change),
    // so remove by swapping with the last.
    for (std::size_t q = 0; q < sender.pending_count;) {
      const Sample& s = queue[q];
      if (s.usable_tick <= tick) {
        if (!sender.has_latest || s.stamp_tick > sender.latest.stamp_tick) sender.latest = s;
        if (!sender.has_latest || s.usable_tick > sender.last_delivery) sender.last_delivery = s.usable_tick;
        sender.has_latest = true;
        queue[q] = queue[--sender.pending_count];
      } else {
        ++q;
      }
    }
    if (!sender.has_latest || tick - sender.last_delivery > timeout_ticks_) continue;

    double gamma = sender.latest.gamma;
    if (compensation_ == AgeCompensation::kExtrapolate && std::isfinite(sender.latest.gamma_dot)) {
      // Signed age: a sample may be stamped ahead of its usable tick (post-step state).
      const double age_ticks =
          static_cast<double>(tick) - static_cast<double>(sender.latest.stamp_tick);
      gamma += sender.latest.gamma_dot * age_ticks * dt_ctrl_;
    }
    fresh_gammas_[fresh_count_] = gamma;
    fresh_ids_[fresh_count_] = sender_ids_[i];
    ++fresh_count_;
  }
  return GammaSpan(fresh_gammas_.data(), fresh_count_);
}

void NeighbourTable::Forget(std::uint16_t id) {
  const int index = IndexOf(id);
  if (index >= 0) senders_[static_cast<std::size_t>(index)] = Sender{};
}

void NeighbourTable::Clear() {
  for (Sender& sender : senders_) sender = Sender{};
  fresh_count_ = 0;
}

}  // namespace fleet::vehicle
