#include "vehicle/core/coordination_law.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fleet::vehicle {

namespace {

bool FinitePositive(double x) { return std::isfinite(x) && x > 0.0; }

std::string Describe(const char* name, double value, const char* rule) {
  return std::string("CoordinationLaw: ") + name + " = " + std::to_string(value) + " (" + rule + ")";
}

}  // namespace

VirtualTimeLimits VirtualTimeLimits::FromLimits(const planner::Limits& limits) {
  const double v_d_max = limits.v_d_max;
  const double a_d_max = limits.a_d_max;
  const double v_max = limits.v_max;
  const double a_max = limits.a_max;
  if (!FinitePositive(v_d_max) || !FinitePositive(a_d_max) || !FinitePositive(v_max) ||
      !FinitePositive(a_max)) {
    throw std::invalid_argument("VirtualTimeLimits: limits {v_d_max " + std::to_string(v_d_max) +
                                ", a_d_max " + std::to_string(a_d_max) + ", v_max " +
                                std::to_string(v_max) + ", a_max " + std::to_string(a_max) +
                                "} (all must be finite and > 0)");
  }
  VirtualTimeLimits out;
  out.gamma_dot_min = 0.0;
  out.gamma_dot_max = v_max / v_d_max;  // Eq. (17)
  out.gamma_ddot_max =
      (a_max - out.gamma_dot_max * out.gamma_dot_max * a_d_max) / v_d_max;  // Eq. (19)
  if (!(out.gamma_ddot_max > 0.0)) {
    // Speed-up headroom would eat the whole acceleration budget: split what is left.
    const double budget = a_max > a_d_max ? a_max + a_d_max : a_max;
    out.gamma_dot_max = std::sqrt(budget / (2.0 * a_d_max));
    out.gamma_ddot_max = (a_max - out.gamma_dot_max * out.gamma_dot_max * a_d_max) / v_d_max;
    out.gamma_dot_max_reduced = true;
  }
  return out;
}

CoordinationLaw::CoordinationLaw(const CoordinationParams& params) : params_(params) {
  // The gains against the ranges CoordinationGains declares (the loader applies the same).
  if (const std::optional<params::Violation> bad = params::Check(static_cast<const CoordinationGains&>(params_))) {
    throw std::invalid_argument("CoordinationLaw: " + bad->key + bad->what);
  }
  const VirtualTimeLimits& l = params_.limits;
  if (!std::isfinite(l.gamma_dot_min) || l.gamma_dot_min < 0.0) {
    throw std::invalid_argument(Describe("gamma_dot_min", l.gamma_dot_min, "must be finite and >= 0"));
  }
  if (!std::isfinite(l.gamma_dot_max) || !(l.gamma_dot_max > l.gamma_dot_min)) {
    throw std::invalid_argument(Describe("gamma_dot_max", l.gamma_dot_max, "must be finite and > gamma_dot_min"));
  }
  if (!FinitePositive(l.gamma_ddot_max)) {
    throw std::invalid_argument(Describe("gamma_ddot_max", l.gamma_ddot_max, "must be finite and > 0"));
  }
}

CoordinationOutput CoordinationLaw::Step(const VirtualTime& own, const CoordinationInput& input,
                                         double dt) const {
  CoordinationOutput out;
  out.time = own;
  if (!FinitePositive(dt) || !std::isfinite(own.gamma) || !std::isfinite(own.gamma_dot)) {
    out.status = CoordinationStatus::kBadStep;
    return out;
  }
  const VirtualTimeLimits& l = params_.limits;
  bool ignored = false;

  double gamma_dot_d = input.gamma_dot_d;
  if (!std::isfinite(gamma_dot_d)) {
    gamma_dot_d = 1.0;
    ignored = true;
  }
  double gamma_ddot_d = input.gamma_ddot_d;
  if (!std::isfinite(gamma_ddot_d)) {
    gamma_ddot_d = 0.0;
    ignored = true;
  }

  const double gamma = own.gamma;
  const double gamma_dot = std::clamp(own.gamma_dot, l.gamma_dot_min, l.gamma_dot_max);

  double gamma_ddot = gamma_ddot_d - params_.b * (gamma_dot - gamma_dot_d);  // Eq. (24), first two terms
  if (params_.enabled) {
    double consensus = 0.0;
    for (const double gamma_j : input.gamma_neighbours) {
      if (!std::isfinite(gamma_j)) {
        ++out.neighbours_skipped;
        continue;
      }
      consensus += gamma - gamma_j;
      ++out.neighbours_used;
    }
    out.consensus = consensus;

    if (input.e_p_W.allFinite() && input.v_c_W.allFinite()) {
      // ᾱ (Eq. 24): e_p along v_c means the vehicle is behind its target → positive → slow down.
      out.alpha_bar = params_.alpha_gain * input.v_c_W.dot(input.e_p_W) /
                      (input.v_c_W.norm() + params_.epsilon);
    } else {
      out.e_p_ignored = true;
    }
    gamma_ddot -= params_.a * consensus + out.alpha_bar;  // Eq. (24), last two terms
  }
  if (out.neighbours_skipped > 0 || out.e_p_ignored) ignored = true;
  out.gamma_ddot_raw = gamma_ddot;

  // Eq. (19): |γ̈| ≤ γ̈_max. A non-finite raw value cannot occur with finite inputs, but a
  // huge neighbour γ_j can overflow the sum: treat ±inf as saturated, NaN as zero.
  if (std::isnan(gamma_ddot)) {
    gamma_ddot = 0.0;
    ignored = true;
  }
  const double gamma_ddot_bound = std::isfinite(input.gamma_ddot_bound)
                                      ? std::max(l.gamma_ddot_max, input.gamma_ddot_bound)
                                      : l.gamma_ddot_max;
  if (std::abs(gamma_ddot) > gamma_ddot_bound) {
    gamma_ddot = std::copysign(gamma_ddot_bound, gamma_ddot);
    out.gamma_ddot_saturated = true;
  }

  // Exact integration of a constant γ̈ over dt, γ̇ stopped at its bounds (Eq. 17, γ̇ ≥ 0).
  double gamma_dot_new = gamma_dot + gamma_ddot * dt;
  double gamma_new = gamma + gamma_dot * dt + 0.5 * gamma_ddot * dt * dt;
  double gamma_ddot_end = gamma_ddot;
  const double bound = gamma_dot_new > l.gamma_dot_max   ? l.gamma_dot_max
                       : gamma_dot_new < l.gamma_dot_min ? l.gamma_dot_min
                                                         : gamma_dot_new;
  if (bound != gamma_dot_new) {
    // gamma_ddot ≠ 0 here: γ̇ started inside the bounds and crossed one.
    const double t_hit = (bound - gamma_dot) / gamma_ddot;
    gamma_new = gamma + gamma_dot * t_hit + 0.5 * gamma_ddot * t_hit * t_hit + bound * (dt - t_hit);
    gamma_dot_new = bound;
    gamma_ddot_end = 0.0;
    out.gamma_dot_saturated = true;
    out.gamma_ddot = t_hit > 0.0 ? gamma_ddot : 0.0;  // 0: pushed against the bound from the start
  } else if ((gamma_dot_new == l.gamma_dot_max && gamma_ddot > 0.0) ||
             (gamma_dot_new == l.gamma_dot_min && gamma_ddot < 0.0)) {
    gamma_ddot_end = 0.0;
    out.gamma_dot_saturated = true;
    out.gamma_ddot = 0.0;
  } else {
    out.gamma_ddot = gamma_ddot;
  }

  out.time.gamma = gamma_new;
  out.time.gamma_dot = gamma_dot_new;
  out.time.gamma_ddot = gamma_ddot_end;
  out.status = ignored ? CoordinationStatus::kInputIgnored : CoordinationStatus::kOk;
  return out;
}

}  // namespace fleet::vehicle
