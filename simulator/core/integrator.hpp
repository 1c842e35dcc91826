#pragma once
/// Classic fourth-order Runge–Kutta step, kept apart from the model.

#include "simulator/core/rigid_body.hpp"

namespace fleet::sim {

/// One RK4 step of length h [s] with the input u held constant over the step (zero-order hold):
///   k1 = f(x, u), k2 = f(x + h/2 k1, u), k3 = f(x + h/2 k2, u), k4 = f(x + h k3, u),
///   x⁺ = x + h/6 (k1 + 2 k2 + 2 k3 + k4),
/// then q_WB is renormalised (RK4 does not keep |q| = 1 exactly).
/// Model: any type with `RigidBodyDerivative Derivative(const RigidBodyState&, const Input&) const`.
/// Precondition: h > 0, x.q_WB unit. Allocation-free.
template <class Model, class Input>
RigidBodyState Rk4Step(const Model& model, const RigidBodyState& x, const Input& u, double h) {
  const RigidBodyDerivative k1 = model.Derivative(x, u);
  const RigidBodyDerivative k2 = model.Derivative(AddScaled(x, k1, 0.5 * h), u);
  const RigidBodyDerivative k3 = model.Derivative(AddScaled(x, k2, 0.5 * h), u);
  const RigidBodyDerivative k4 = model.Derivative(AddScaled(x, k3, h), u);
  RigidBodyState next = AddScaled(x, k1, h / 6.0);
  next = AddScaled(next, k2, h / 3.0);
  next = AddScaled(next, k3, h / 3.0);
  next = AddScaled(next, k4, h / 6.0);
  next.q_WB.normalize();
  return next;
}

}  // namespace fleet::sim
