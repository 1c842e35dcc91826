#pragma once
/// Counts the samples a process refuses and logs them rate-limited: the first few, then every
/// 1000th, each line with what was refused, how many so far and why. Thread-safe; Reject
/// allocates nothing beyond the log line it prints.

#include <atomic>
#include <cstdint>
#include <string>

#include <spdlog/spdlog.h>

namespace fleet::dds_edge {

class RejectionLog {
 public:
  static constexpr std::uint64_t kLoggedFirst = 5;
  static constexpr std::uint64_t kLoggedEvery = 1000;

  /// `what` names the samples, e.g. the topic: "fleet/sim_tick".
  explicit RejectionLog(std::string what) : what_(std::move(what)) {}

  /// Counts one refused sample; logs it when it is among the first kLoggedFirst or every
  /// kLoggedEvery-th. Returns the count so far.
  std::uint64_t Reject(const std::string& why) {
    const std::uint64_t count = ++count_;
    if (count <= kLoggedFirst || count % kLoggedEvery == 0) {
      spdlog::warn("{}: rejected sample ({} so far): {}", what_, count, why);
    }
    return count;
  }

  std::uint64_t count() const { return count_.load(); }
  const std::string& what() const { return what_; }

 private:
  std::string what_;
  std::atomic<std::uint64_t> count_{0};
};

}  // namespace fleet::dds_edge
