#pragma once
/// The timing law of a segment and the kinematic polynomials it induces, all in Bernstein
/// form in normalised time τ = t_d / T ∈ [0, 1] (docs/equations.md, "Mathematics and conventions").
///
/// θ(τ) = dζ/dt_d = Σ_{k=0..2} θ_k b²_k(τ) [1/s]                                   (Eq. 4)
/// ζ(τ) = T ∫₀^τ θ(s) ds, a cubic; ζ(1) = T (θ_0 + θ_1 + θ_2)/3                     (Eq. 5)
/// v(τ) = σ(ζ(τ)) θ(τ) [m/s], degree 14 for a PH quintic (σ quartic)               (Eq. 9)
/// a(τ) = p''(ζ(τ)) θ(τ)² + p'(ζ(τ)) θ'(τ)/T [m/s²], a vector of degree 13         (Eq. 10)
/// |a(τ)|² [m²/s⁴], degree 26                                                      (Eq. 11)
/// p(ζ(τ)) [m], degree 15                                                          (Eq. 12)
///
/// Degrees are given for a quintic path; the functions accept any degree n (results then have
/// degrees 3n, 3n−1, … accordingly). Preconditions: T > 0; the compositions are exact
/// polynomial identities for any θ, and match Trajectory::Evaluate (which clamps ζ to [0, 1])
/// when the segment passes CheckSegment (θ_k ≥ 0, ζ(1) = 1).

#include <array>

#include <Eigen/Core>

#include "planner/trajectory/bezier.hpp"
#include "planner/trajectory/ph_quintic.hpp"
#include "planner/trajectory/trajectory.hpp"

namespace fleet::planner {

using TimingCoefficients = std::array<double, 3>;  ///< θ_0, θ_1, θ_2 [1/s]

/// θ(τ) [1/s], degree 2 (Eq. 4).
BernsteinPolynomial ThetaPolynomial(const TimingCoefficients& theta);

/// ζ(τ) = T ∫₀^τ θ, degree 3: (T/3) (0, θ_0, θ_0 + θ_1, θ_0 + θ_1 + θ_2) (Eq. 5).
BernsteinPolynomial ZetaPolynomial(const TimingCoefficients& theta, double duration);

/// Speed v(τ) = σ(ζ(τ)) θ(τ) [m/s] for a PH path with parametric speed σ (Eq. 9);
/// `sigma` is PhQuintic::sigma (degree 4), the result has degree 14.
BernsteinPolynomial SpeedPolynomial(const Eigen::Ref<const BernsteinPolynomial>& sigma,
                                    const TimingCoefficients& theta, double duration);
BernsteinPolynomial SpeedPolynomial(const PhQuintic& path, const TimingCoefficients& theta,
                                    double duration);

/// Velocity vector dp/dt_d = p'(ζ(τ)) θ(τ) [m/s], degree 14 — valid for any path (PH or not);
/// DotBezier of it with itself is v², degree 28.
ControlPoints<3> VelocityCurve(const Eigen::Ref<const Eigen::Matrix3Xd>& spatial,
                               const TimingCoefficients& theta, double duration);

/// Acceleration vector d²p/dt_d² = p''(ζ) θ² + p'(ζ) θ'(τ)/T [m/s²], degree 13 (Eq. 10).
ControlPoints<3> AccelerationCurve(const Eigen::Ref<const Eigen::Matrix3Xd>& spatial,
                                   const TimingCoefficients& theta, double duration);

/// Squared acceleration |a(τ)|² [m²/s⁴], degree 26 (Eq. 11), bounded against a_d,max².
BernsteinPolynomial AccelerationSquaredPolynomial(
    const Eigen::Ref<const Eigen::Matrix3Xd>& spatial, const TimingCoefficients& theta,
    double duration);

/// The trajectory p(ζ(τ)) as a Bézier curve in τ [m], degree 15 (Eq. 12).
ControlPoints<3> TrajectoryCurve(const Eigen::Ref<const Eigen::Matrix3Xd>& spatial,
                                 const TimingCoefficients& theta, double duration);
/// Same, for a Segment (its spatial points, timing and duration).
ControlPoints<3> TrajectoryCurve(const Segment& segment);

/// Control points of p_a(τ) − p_b(τ) for temporal deconfliction (Eq. 12): both trajectories
/// share τ (the same T); the lower-degree one is elevated. Its minimum distance to the origin
/// (MinDistanceToPoint) is the minimum separation of the two vehicles over the segment.
ControlPoints<3> RelativeTrajectory(const Eigen::Ref<const Eigen::Matrix3Xd>& a,
                                    const Eigen::Ref<const Eigen::Matrix3Xd>& b);

/// A Segment flying `path` with the timing law θ and duration T (no validation: see
/// CheckSegment).
Segment MakeSegment(const PhQuintic& path, const TimingCoefficients& theta, double duration);

}  // namespace fleet::planner
