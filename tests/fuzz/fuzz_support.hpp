#pragma once
// What the sample fuzz targets share: a mutator that turns the fuzzer's bytes into changes of a
// valid sample ("structured bytes": each change picks a field and a new value — a special double,
// a value near the old one or its boundary, any bit pattern), the mission they run against, and a
// hard failure for a broken oracle.
//
// Starting from a valid sample (the one the real sender writes) keeps the fuzzer past the first
// check of every validator: most inputs change one to a few fields, and coverage shows which of
// those a validator lets through to the code behind it.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>

#include <fuzzer/FuzzedDataProvider.h>

#include "planner/trajectory/trajectory.hpp"
#include "config/loader/mission.hpp"

namespace fleet::fuzz {

[[noreturn]] inline void Fail(const char* target, const std::string& what) {
  std::fprintf(stderr, "%s: %s\n", target, what.c_str());
  std::abort();
}

class Mutator {
 public:
  Mutator(const std::uint8_t* data, std::size_t size) : fdp_(data, size) {}

  bool More() { return fdp_.remaining_bytes() > 0; }
  /// One of n choices (0 once the bytes are used up).
  std::size_t Pick(std::size_t n) { return n == 0 ? 0 : fdp_.ConsumeIntegralInRange<std::size_t>(0, n - 1); }
  bool Bool() { return fdp_.ConsumeBool(); }

  /// A new value for a double that was `base`.
  double Number(double base) {
    static constexpr double kSpecial[] = {0.0,     -0.0,   1.0,     -1.0,   1e-300, 1e300,  -1e300, 1e7,
                                          1e8,     1e6,    9.2e9,   0x1p53, 0x1p63, 0x1p64, 1e-9,   5e-324,
                                          1.7e308, -1e7,   3600.0,  1e4};
    switch (Pick(9)) {
      case 0: return std::numeric_limits<double>::quiet_NaN();
      case 1: return Bool() ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
      case 2: return kSpecial[Pick(sizeof kSpecial / sizeof kSpecial[0])];
      case 3: return base * (1.0 + fdp_.ConsumeFloatingPointInRange<double>(-1e-5, 1e-5));  // at a boundary
      case 4: return base + fdp_.ConsumeFloatingPointInRange<double>(-10.0, 10.0);
      case 5: return base * fdp_.ConsumeFloatingPointInRange<double>(-100.0, 100.0);
      case 6: return -base;
      case 7: return fdp_.ConsumeFloatingPoint<double>();
      default: {  // any bit pattern
        const std::uint64_t bits = fdp_.ConsumeIntegral<std::uint64_t>();
        double x = 0.0;
        std::memcpy(&x, &bits, sizeof x);
        return x;
      }
    }
  }

  /// A new value for an integer that was `base`.
  template <class Int>
  Int Integer(Int base) {
    switch (Pick(5)) {
      case 0: return 0;
      case 1: return std::numeric_limits<Int>::max();
      case 2: {  // a neighbour, wrapping round (in the unsigned type: no overflow)
        using Unsigned = std::make_unsigned_t<Int>;
        return static_cast<Int>(static_cast<Unsigned>(static_cast<Unsigned>(base) + static_cast<Unsigned>(Pick(5)) -
                                                      Unsigned{2}));
      }
      case 3: return static_cast<Int>(Pick(8));                                                  // a small id
      default: return fdp_.ConsumeIntegral<Int>();
    }
  }

  /// A string of at most `max` characters: one of `known` (a valid spelling) or other bytes.
  template <std::size_t N>
  std::string Text(const char* const (&known)[N], std::size_t max) {
    if (Bool()) return known[Pick(N)];
    return fdp_.ConsumeRandomLengthString(max);
  }

  FuzzedDataProvider& provider() { return fdp_; }

 private:
  FuzzedDataProvider fdp_;
};

/// Stores any 32-bit value in an IDL enum member, as the generated deserializer does with what
/// comes off the wire (a value outside the enum is not a valid enum value: only its bytes are set).
template <class Enum>
void SetRawEnum(Enum& member, std::uint32_t raw) {
  static_assert(sizeof(Enum) == sizeof raw, "IDL enums are 32-bit");
  std::memcpy(&member, &raw, sizeof raw);
}

/// The mission every sample target runs against: three vehicles (1 is the receiver), their plan
/// (config/plans/given_plan_three.json's, inlined), an obstacle, avoidance on.
inline constexpr const char* kMissionYaml = R"(
mission:
  name: fuzz
  separation: {planning: 2.0, required: 1.0}
vehicles:
  - id: 1
    start: {position: [0, 0, 2], speed: 0, course: 0}
    goal:  {position: [30, 22, 6], speed: 2, course: 0}
  - id: 2
    start: {position: [0, 6, 2], speed: 0, course: 0}
    goal:  {position: [30, 28, 6], speed: 2, course: 0}
    limits: {v_d_max: 6, a_d_max: 4, v_max: 8, a_max: 10}
  - id: 3
    start: {position: [0, 12, 2], speed: 0, course: 0}
    goal:  {position: [30, 34, 6], speed: 2, course: 0}
network: {topology: all_to_all, loss: 0.1, delay_ticks: 1, seed: 3}
obstacles:
  - {id: 4, radius: 0.5, position: [15, 10, 4], velocity: [0, -1, 0]}
avoidance: {detection_range: 20.0}
simulation: {dt_ctrl: 0.01, dt_phys: 0.001, start_time: 1.0}
)";

inline const mission::Mission& TheMission() {
  static const mission::Mission mission = mission::ParseMission(kMissionYaml, "/fuzz/mission.yaml");
  return mission;
}

/// Vehicle `id`'s segment of given_plan_three (one quintic of 15 s from rest).
inline planner::Segment PlanSegment(std::uint16_t id) {
  const double y = 6.0 * (id - 1);
  planner::Segment s;
  s.duration = 15.0;
  s.spatial = {Eigen::Vector3d(0, y, 2),      Eigen::Vector3d(4, y, 2),      Eigen::Vector3d(12, y - 3, 3),
               Eigen::Vector3d(18, y + 20, 5), Eigen::Vector3d(26, y + 22, 6), Eigen::Vector3d(30, y + 22, 6)};
  s.timing = {0.0, 0.1, 0.1};
  return s;
}

}  // namespace fleet::fuzz
