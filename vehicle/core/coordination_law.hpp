#pragma once
/// Time-coordination control law of the virtual time ("Time-coordination control", Eqs. 17, 19,
/// 24, 25): each vehicle adjusts the pace γ̇_i of its virtual target so that all γ_i agree
/// (Eq. 21) and run at the shared rate γ̇_d (Eq. 22), and so that a vehicle that lags its target
/// makes its target — and through consensus everybody's — slow down.

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "config/parameters/parameter.hpp"
#include "planner/trajectory/limits.hpp"
#include "vehicle/core/virtual_target.hpp"

namespace fleet::vehicle {

/// A read-only view of neighbour virtual times γ_j (no ownership, no allocation): C++17 has no
/// std::span. Valid while the viewed storage is.
class GammaSpan {
 public:
  GammaSpan() = default;
  GammaSpan(const double* data, std::size_t size) : data_(data), size_(size) {}
  // Implicit on purpose, like std::span.
  template <std::size_t N>
  GammaSpan(const std::array<double, N>& values) : data_(values.data()), size_(N) {}
  GammaSpan(const std::vector<double>& values) : data_(values.data()), size_(values.size()) {}

  const double* begin() const { return data_; }
  const double* end() const { return data_ + size_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  double operator[](std::size_t i) const { return data_[i]; }

 private:
  const double* data_ = nullptr;
  std::size_t size_ = 0;
};

/// Saturation limits of the virtual time (Eqs. 17, 19).
struct VirtualTimeLimits {
  double gamma_dot_min = 0.0;    ///< γ̇_min [-], ≥ 0: targets never run backwards
  double gamma_dot_max = 1.479;  ///< γ̇_max [-], > γ̇_min
  double gamma_ddot_max = 0.39;  ///< γ̈_max [1/s], > 0; |γ̈| ≤ γ̈_max
  /// True when Eq. (19) with γ̇_max = v_max/v_d_max left no room for γ̈ and γ̇_max was reduced.
  bool gamma_dot_max_reduced = false;

  /// From the vehicle limits:
  ///   γ̇_max = v_max / v_d_max                                  (Eq. 17, with equality)
  ///   γ̈_max = (a_max − γ̇_max² a_d_max) / v_d_max              (Eq. 19, with equality)
  /// If that γ̈_max is ≤ 0 the speed-up is traded for acceleration: γ̇_max is reduced to
  ///   γ̇_max² = (a_max + a_d_max) / (2 a_d_max),  γ̈_max = (a_max − a_d_max) / (2 v_d_max),
  /// i.e. the headroom a_max − a_d_max above the planned pace (Eq. 8) is split evenly between
  /// the γ̇² and the γ̈ terms of Eq. (19) (then γ̇_max > 1 still). If even a_max ≤ a_d_max
  /// (Eq. 8 violated; the mission loader rejects this) the split is of a_max itself:
  ///   γ̇_max² = a_max / (2 a_d_max),  γ̈_max = a_max / (2 v_d_max).
  /// Either way Eqs. (17) and (19) hold as inequalities. γ̇_min = 0.
  /// Throws std::invalid_argument unless all four limits are finite and > 0.
  static VirtualTimeLimits FromLimits(const planner::Limits& limits);
};

/// The gains of Eq. (24): the mission file's `coordination:` section (keys, defaults and ranges
/// defined here only). With a = 2, b = 3 a mode of Laplacian eigenvalue λ decays like the roots of
/// s² + b s + a λ (the line of 3: slowest −1/s; all-to-all, λ = 3: b/2 = 1.5/s).
struct CoordinationGains {
  double a = 2.0;           ///< consensus gain [1/s²], > 0
  double b = 3.0;           ///< speed-tracking gain [1/s], > 0
  double epsilon = 0.5;     ///< ε of ᾱ [m/s], > 0
  double alpha_gain = 1.0;  ///< scale of ᾱ [1/(m s)], ≥ 0
  /// false: no consensus and no ᾱ term — each target tracks γ̇_d alone (an uncoordinated
  /// baseline); the saturation still applies.
  bool enabled = true;

  template <class Self, class Visitor>
  static void Parameters(Self& self, Visitor& visit) {
    visit.Number("a", self.a, params::kPositive);
    visit.Number("b", self.b, params::kPositive);
    visit.Number("epsilon", self.epsilon, params::kPositive);
    visit.Number("alpha_gain", self.alpha_gain, params::kNonNegative);
    visit.Bool("enabled", self.enabled);
  }
  std::optional<params::Violation> Relations() const { return std::nullopt; }
};

/// The gains, and the saturation of Eqs. (17), (19) from the vehicle's limits.
struct CoordinationParams : CoordinationGains {
  VirtualTimeLimits limits = VirtualTimeLimits::FromLimits(planner::Limits{});
};

/// Per-tick inputs of Eq. (24).
struct CoordinationInput {
  double gamma_dot_d = 1.0;   ///< γ̇_d [-], shared desired pace; non-finite → 1
  double gamma_ddot_d = 0.0;  ///< γ̈_d [1/s], its rate; non-finite → 0
  /// While a stop is in force (StopGuard): the stop's |γ̈| [1/s], the deceleration the vehicle
  /// limits allow (Eq. 19 at γ̇ ≤ 1), used as the saturation bound when larger than γ̈_max;
  /// 0 (or non-finite) otherwise.
  double gamma_ddot_bound = 0.0;
  /// γ_j of the neighbours whose messages are usable at this tick [s] (see NeighbourTable,
  /// which also compensates their age). Non-finite values are skipped.
  GammaSpan gamma_neighbours;
  Eigen::Vector3d e_p_W = Eigen::Vector3d::Zero();  ///< e_p = p_c − p [m] (Eq. 20); non-finite → 0
  Eigen::Vector3d v_c_W = Eigen::Vector3d::Zero();  ///< v_c, target velocity [m/s]; non-finite → 0
};

enum class CoordinationStatus {
  kOk,
  kInputIgnored,  ///< a non-finite input was replaced as documented; the step was taken
  kBadStep,       ///< dt not finite and > 0, or the own state not finite: state returned as is
};

struct CoordinationOutput {
  VirtualTime time;  ///< the new state after dt
  CoordinationStatus status = CoordinationStatus::kOk;
  double alpha_bar = 0.0;       ///< ᾱ_i(e_p) as applied (alpha_gain included) [1/s]
  double consensus = 0.0;       ///< Σ_j (γ_i − γ_j) over the neighbours used [s]
  double gamma_ddot_raw = 0.0;  ///< Eq. (24) before saturation [1/s]
  /// γ̈ in effect at the start of the step (after saturation; 0 when γ̇ sits on a bound it is
  /// pushed against): the γ̈ of this tick's acceleration feed-forward a_c = p_d'' γ̇² + p_d' γ̈.
  double gamma_ddot = 0.0;
  int neighbours_used = 0;
  int neighbours_skipped = 0;   ///< non-finite γ_j
  bool e_p_ignored = false;     ///< e_p or v_c non-finite: ᾱ = 0
  bool gamma_ddot_saturated = false;  ///< |γ̈_raw| > γ̈_max
  bool gamma_dot_saturated = false;   ///< γ̇ reached γ̇_min or γ̇_max during the step
};

/// The coordination law (Eq. 24) with saturation (Eqs. 17, 19):
///   γ̈_i = γ̈_d − b(γ̇_i − γ̇_d) − a Σ_{j∈N_i} (γ_i − γ_j) − ᾱ_i(e_p),
///   ᾱ_i = alpha_gain · v_cᵀ e_p / (|v_c| + ε),
/// with e_p = p_c − p (Eq. 20): a vehicle behind its target has e_p along v_c, so ᾱ > 0 and its
/// target slows down and waits for it; its neighbours follow through the consensus term.
/// Then γ̈ is clamped to [−γ̈_max, γ̈_max] and integrated exactly over dt as a constant,
/// with γ̇ held in [γ̇_min, γ̇_max]: if γ̇ reaches a bound within the step it stays there for the
/// rest of the step. The returned γ̈ is the one in effect at the end of the step (0 when γ̇
/// ends on a bound pushed outwards), consistent with the returned γ̇ for the virtual target's
/// a_c = p_d'' γ̇² + p_d' γ̈ (Eq. 14).
/// Stateless apart from the parameters; does not allocate; never throws after construction.
class CoordinationLaw {
 public:
  /// Throws std::invalid_argument unless a, b, ε > 0, alpha_gain ≥ 0 (all finite),
  /// 0 ≤ γ̇_min < γ̇_max and γ̈_max > 0.
  explicit CoordinationLaw(const CoordinationParams& params = {});

  /// The initial condition (Eq. 25): γ = 0, γ̇ = 1, γ̈ = 0.
  static VirtualTime InitialTime() { return VirtualTime{0.0, 1.0, 0.0}; }

  /// One control tick of length dt [s] from the own state `own` (γ_i, γ̇_i; its γ̈ is unused).
  /// An own γ̇ outside [γ̇_min, γ̇_max] is first clamped into it.
  CoordinationOutput Step(const VirtualTime& own, const CoordinationInput& input, double dt) const;

  const CoordinationParams& params() const { return params_; }

 private:
  CoordinationParams params_;
};

}  // namespace fleet::vehicle
