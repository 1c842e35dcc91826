#pragma once
/// How a core declares the parameters a mission file sets: each core's settings struct owns its
/// fields' defaults (their initialisers) and, in one `Parameters` function, each field's file key
/// and allowed range. The loader reads the file through that function, and `Check` applies the
/// same ranges to a struct built in code, so a parameter has one definition.
///
///   struct Gains {
///     double kp = 4.0;
///     template <class Self, class Visitor> static void Parameters(Self& self, Visitor& visit) {
///       visit.Number("kp", self.kp, params::kPositive);
///     }
///   };
///
/// A visitor has Number(key, double&, Bound), Bool(key, bool&) and Section(key, settings&) (a
/// nested map whose struct declares Parameters in turn).

#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

namespace fleet::params {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// The shortest decimal that reads back as the same double, for messages.
inline std::string FormatNumber(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

/// An allowed interval for a number; open or closed at each end. Every bound also requires a
/// finite value.
struct Bound {
  double lo = -kInf;
  bool lo_open = false;
  double hi = kInf;
  bool hi_open = false;

  bool Contains(double x) const {
    return std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  std::string Text() const {
    if (std::isinf(lo) && std::isinf(hi)) return "must be finite";
    if (std::isinf(hi)) return std::string("must be ") + (lo_open ? "> " : ">= ") + FormatNumber(lo);
    if (std::isinf(lo)) return std::string("must be ") + (hi_open ? "< " : "<= ") + FormatNumber(hi);
    return std::string("must be in ") + (lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) +
           (hi_open ? ")" : "]");
  }
};

inline constexpr Bound kAnyFinite{};
inline constexpr Bound kPositive{0.0, true, kInf, false};
inline constexpr Bound kNonNegative{0.0, false, kInf, false};
inline constexpr Bound kUnitInterval{0.0, false, 1.0, false};
/// (0, 1]: a fraction that may not be zero.
inline constexpr Bound kPositiveFraction{0.0, true, 1.0, false};
/// (0, 1).
inline constexpr Bound kOpenUnitInterval{0.0, true, 1.0, true};
/// An angle strictly between 0 and 90 degrees.
inline constexpr Bound kAcuteAngleDeg{0.0, true, 90.0, true};
/// Every time in a mission is at most this [s] (11.6 days): a longer one is a typo, and the
/// processes count time in control ticks and in nanoseconds of the wall clock.
inline constexpr double kMaxMissionSeconds = 1e6;
inline constexpr Bound kTime{0.0, false, kMaxMissionSeconds, false};
inline constexpr Bound kPositiveTime{0.0, true, kMaxMissionSeconds, false};

/// A parameter outside its range: the dotted key inside the settings struct, and why.
struct Violation {
  std::string key;   ///< e.g. "max_deviation.position"
  std::string what;  ///< e.g. " = -1 (must be > 0)"
};

namespace detail {
class Checker {
 public:
  explicit Checker(std::string prefix) : prefix_(std::move(prefix)) {}
  void Number(const char* key, double value, const Bound& bound) {
    if (!found && !bound.Contains(value)) {
      found = Violation{prefix_ + key, " = " + FormatNumber(value) + " (" + bound.Text() + ")"};
    }
  }
  void Bool(const char*, bool) {}
  template <class Settings>
  void Section(const char* key, const Settings& section) {
    if (found) return;
    const std::string inner_prefix = prefix_ + key + ".";
    Checker inner(inner_prefix);
    Settings::Parameters(section, inner);
    if (inner.found) {
      found = inner.found;
    } else if (std::optional<Violation> rule = section.Relations()) {
      found = Violation{inner_prefix + rule->key, rule->what};
    }
  }
  std::optional<Violation> found;

 private:
  std::string prefix_;
};
}  // namespace detail

/// The first parameter of `settings` outside its range, or a rule between parameters the struct's
/// `Relations()` reports; nothing when every one is allowed.
template <class Settings>
std::optional<Violation> Check(const Settings& settings) {
  detail::Checker checker("");
  Settings::Parameters(settings, checker);
  if (!checker.found) checker.found = settings.Relations();
  return checker.found;
}

}  // namespace fleet::params
