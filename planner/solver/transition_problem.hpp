#pragma once
/// The cooperative trajectory-generation problem of Eq. (6) for the transition segment (from
/// each vehicle's start to its goal), written as a nonlinear programme: variables, bounds, cost,
/// constraints, a sparse constraint Jacobian and the Hessian of the Lagrangian. No Ipopt in this
/// file (ipopt_transition_nlp.hpp adapts it).
///
/// Variables (all scaled to O(1)), per vehicle i with reference length L_i (the chord |p_f − p_i|,
/// at least kMinReferenceLength):
///   x = |d_i| / L_i, y = |d_f| / L_i   end-derivative magnitudes (m per unit ζ, over L_i), > 0
///   φ_0, φ_2 [rad]                      the PH quintic's free angles
///   ψ_i [rad] (only when start.course is absent), ψ_f [rad] (only when goal.course is absent)
/// and one common duration T_d = T_ref · x_T [s] (simultaneous arrival): 4N + 1 variables plus one
/// per free end course.
///
/// Path (Eq. 2): PhQuinticHermite(p_i, p_f, |d_i| t_i, |d_f| t_f, φ_0, φ_2), with the unit end
/// tangents t = (cos γ cos ψ, cos γ sin ψ, sin γ) from course ψ and flight_path γ (Eq. 7). The
/// construction is done in a per-vehicle frame whose x axis is the chord direction, so the
/// quaternion square roots stay far from their branch cut (the −x axis) and the path is a smooth
/// function of the variables; the control points are rotated back to the world frame.
/// Timing law (Eqs. 3–5): θ_0 = v_i / |d_i|, θ_2 = v_f / |d_f| (so the boundary speeds hold exactly),
/// θ_1 = 3/T_d − θ_0 − θ_2 (so ζ(1) = 1 exactly).
///
/// Constraints (rows), per vehicle i, in this order:
///   T_d (θ_0 + θ_2) / 3 ≤ 1 − theta_margin                   (θ_1 ≥ 0)
///   max_{τ∈I_k} v(τ) / v_d_max ≤ 1 − margin, k = 1..K          (Eqs. 9, 11)
///   max_{τ∈I_k} a²(τ) / a_d_max² ≤ (1 − margin)², k = 1..K     (Eqs. 10, 11)
///   a(1)_c / a_d_max = 0, c = x, y, z (world frame)            only where goal.zero_acceleration
/// (so vehicles may have different row counts: vehicle_row(i)), then per pair i < j
/// (lexicographic order):
///   temporal: min_{τ∈I'_k} |p_i(τ) − p_j(τ)| / E_d ≥ 1 + margin, k = 1..K'  (Eq. 12)
///   spatial:  min_{s∈J_a, u∈J_b} |p_i(s) − p_j(u)| / E_d ≥ 1 + margin, J_a, J_b the halves of [0, 1]
/// where I_k = [(k−1)/K, k/K] (K = `pieces`, K' = `separation_pieces`). The goal-acceleration
/// rows make the join with a road sweep that begins straight at constant speed C²: a(1) =
/// p''(1) θ_2² + p'(1) 2 (θ_2 − θ_1) / T_d = 0 asks for zero curvature at the goal and zero
/// tangential acceleration; they are pointwise at τ = 1 (no extremiser), exact equalities. Splitting [0, 1] keeps
/// each row's extremum unique far more often: the optimum of a minimax problem sits where several
/// local maxima are equal, and with one row per piece those maxima are separate smooth rows
/// instead of a kink of one.
/// The extrema are certified values (MaxBernstein, MinDistanceToPoint, MinDistanceBetweenCurves);
/// their gradients follow Danskin's theorem: d/dx max_τ f(τ; x) = ∂f/∂x (τ*; x) at the maximiser
/// τ* (a fixed parameter), with ∂f/∂x exact by forward-mode automatic differentiation of the
/// pointwise evaluation (generic_flight.hpp: each vehicle's flight once per x with derivatives in
/// its own few variables, then one evaluation per row).
/// For a distance the derivative is u·∂Δ/∂x with u the unit vector between the closest points (a
/// normal direction when they coincide), which stays informative at zero distance.
/// Second derivatives (LagrangianHessian): second differences of each row's pointwise function in
/// (variables, extremiser), reduced to the envelope's Hessian H_xx − H_xp H_pp⁻¹ H_px where the
/// extremiser is interior. Ipopt's limited-memory quasi-Newton Hessian was tried first: on Table I
/// it needed 200–400 iterations (the time cost never reached tol = 1e-6 in 400), against 30–80
/// Newton iterations with this one. The solver damps each term's negative curvature
/// (LagrangianHessian's `negative_curvature`): the exact Lagrangian is indefinite on the rows' null
/// space at most iterates, which made Ipopt factorise about twice per iteration (inertia
/// correction) and take long steps near folds of a row's extremum.
///
/// Cost: length: Σ_i arc_i / Σ_i L_i (closed form) plus kLengthCostTimeWeight × T_d / T_ref;
/// time: T_d / T_ref plus kTimeCostLengthWeight × the length term. The small second terms only
/// select among solutions of (nearly) equal primary cost: without them the primary cost is flat
/// along T_d (length) or along the path shapes (time), and the iterates wander along that flat
/// direction instead of converging.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "planner/trajectory/bernstein_bounds.hpp"
#include "planner/trajectory/ph_quintic.hpp"
#include "planner/trajectory/timing_law.hpp"
#include "planner/trajectory/trajectory.hpp"
#include "config/loader/mission.hpp"
#include "planner/solver/generic_flight.hpp"

namespace fleet::planner {

inline constexpr double kMinReferenceLength = 1.0;     ///< [m] lower bound of L_i (start = goal)
inline constexpr double kTimeCostLengthWeight = 1e-2;  ///< tie-breaker weight of the time cost
inline constexpr double kLengthCostTimeWeight = 1e-3;  ///< tie-breaker weight of the length cost

/// Where vehicle i's variables sit in x; −1: not a variable (the course is given).
struct VehicleVariables {
  int d_i = -1;           ///< |d_i| / L_i
  int d_f = -1;           ///< |d_f| / L_i
  int phi_0 = -1;         ///< [rad]
  int phi_2 = -1;         ///< [rad]
  int course_start = -1;  ///< ψ_i [rad]
  int course_goal = -1;   ///< ψ_f [rad]
  std::vector<int> all;   ///< the indices above that exist, ascending
};

/// One vehicle's transition as a variable vector makes it.
struct TransitionFlight {
  PhQuintic path;                 ///< world frame [m]
  TimingCoefficients theta{};     ///< [1/s]
  double duration = 0.0;          ///< T_d [s]
  Eigen::Vector3d t_start = Eigen::Vector3d::UnitX();  ///< unit tangent at the start
  Eigen::Vector3d t_goal = Eigen::Vector3d::UnitX();   ///< unit tangent at the goal
};

/// Unit tangent (cos γ cos ψ, cos γ sin ψ, sin γ) from course ψ and flight-path angle γ [rad].
Eigen::Vector3d TangentFromAngles(double course, double flight_path);

/// PhQuinticHermite built in the frame R_WL (columns: the local axes in world coordinates) and
/// rotated back: control points and hodograph in the world frame; σ and the arc length are
/// frame-independent. φ_0, φ_2 are the angles of the local construction.
PhQuintic PhQuinticHermiteInFrame(const Eigen::Matrix3d& R_WL, const Eigen::Vector3d& p_i,
                                  const Eigen::Vector3d& p_f, const Eigen::Vector3d& d_i,
                                  const Eigen::Vector3d& d_f, double phi_0, double phi_2);

/// A rotation whose x axis is `direction` (any non-zero vector; the identity for zero).
Eigen::Matrix3d FrameAlong(const Eigen::Vector3d& direction);

/// The acceleration a path demands at its ends from the end speeds alone, max(κ(0) v_0², κ(1) v_1²)
/// [m/s²]: the normal part of Eq. (10) there, whatever the timing law.
double EndTurnAcceleration(const PhQuintic& path, double v_0, double v_1);

/// Certified maximum of a Bernstein polynomial compared with `limit` (same units): to
/// `relative_tolerance` × max(limit, max |b_k|), so a value far above its limit is not resolved
/// finer than it needs, and the tolerance never falls below the bounder's rounding floor.
BernsteinExtremum CertifiedMax(const Eigen::Ref<const BernsteinPolynomial>& polynomial, double limit,
                               double relative_tolerance);

/// Certified check of one flight against tightened limits: θ_1 ≥ 0, max v ≤ (1 − margin) v_d_max
/// (never below `boundary_speed`, which the ends attain exactly), max a² ≤ ((1 − margin) a_d_max)²
/// (Eqs. 9–11).
bool FlightWithinLimits(const PhQuintic& path, const TimingCoefficients& theta, double duration,
                        const mission::Limits& limits, double margin, double boundary_speed);

struct TransitionProblemOptions {
  double margin = 1e-3;        ///< relative tightening of v_d_max, a_d_max and E_d
  double theta_margin = 1e-6;  ///< keeps θ_1 ≥ 0 through the solver's constraint tolerance
  double relative_tolerance = 1e-9;  ///< certified extrema, relative to the limit they meet
  int pieces = 4;              ///< K: sub-intervals of τ of the speed and acceleration rows
  int separation_pieces = 2;   ///< sub-intervals of τ of the temporal separation rows
  /// Threads that evaluate rows (constraints, Hessian) at once; every count gives the same values.
  int threads = 1;
};

/// Values and maximisers of every constraint at one x (what the derivatives need).
struct ConstraintPoint {
  double value = 0.0;
  double s1 = 0.0;  ///< τ* (or s* of path i for spatial), global parameter in [0, 1]
  double s2 = 0.0;  ///< u* of path j (spatial only)
  bool interior1 = false;  ///< s1 lies strictly inside its piece (it moves with x)
  bool interior2 = false;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< unit closest-point direction (pairs)
};

class TransitionProblem {
 public:
  /// Precondition: the mission has at least one vehicle (SolveMission validates). `pairs`
  /// (vehicle indices i < j) selects the pairs given separation rows; nullopt: all pairs.
  explicit TransitionProblem(const mission::Mission& mission, const TransitionProblemOptions& options = {},
                             const std::optional<std::vector<std::pair<int, int>>>& pairs = std::nullopt);
  ~TransitionProblem();
  TransitionProblem(const TransitionProblem&) = delete;
  TransitionProblem& operator=(const TransitionProblem&) = delete;

  int num_vehicles() const { return static_cast<int>(vehicles_.size()); }
  int num_variables() const { return num_variables_; }
  int num_constraints() const { return static_cast<int>(rows_.size()); }
  int duration_index() const { return num_variables_ - 1; }
  const VehicleVariables& variables(int i) const { return vehicles_[static_cast<std::size_t>(i)].index; }
  double reference_length(int i) const { return vehicles_[static_cast<std::size_t>(i)].length; }
  double reference_duration() const { return reference_duration_; }
  const std::vector<std::pair<int, int>>& pairs() const { return pairs_; }
  /// Rows of pair p (index into pairs()) are pair_row(p) .. pair_row(p) + rows_per_pair() − 1;
  /// the rows before pair_row(0) are the vehicles' (the same for every choice of pairs).
  int pair_row(int p) const { return vehicle_rows_ + p * rows_per_pair_; }
  /// Rows of vehicle i are vehicle_row(i) .. vehicle_row(i + 1) − 1 (vehicle_row(num_vehicles())
  /// is pair_row(0)): 1 + 2K, plus 3 where the goal has zero_acceleration.
  int vehicle_row(int i) const { return vehicle_row_[static_cast<std::size_t>(i)]; }
  /// True where vehicle i's goal must be reached with a(T_d) = 0 (it has goal-acceleration rows).
  bool zero_goal_acceleration(int i) const { return vehicles_[static_cast<std::size_t>(i)].zero_acceleration; }
  int rows_per_pair() const { return rows_per_pair_; }
  bool temporal() const { return deconfliction_ == mission::Deconfliction::kTemporal; }

  /// Variable bounds (x_l, x_u of size num_variables()).
  void VariableBounds(double* lower, double* upper) const;
  /// Constraint bounds (g_l, g_u of size num_constraints()); ±1e19 means none (Ipopt's infinity).
  void ConstraintBounds(double* lower, double* upper) const;

  /// Initial course angle ψ [rad] of a free end: the heading of the chord (0 if vertical).
  double ChordCourse(int i) const;

  /// Vehicle i's transition for the variables x (size num_variables()).
  TransitionFlight Flight(int i, const double* x) const;

  /// Scaled cost J(x) and its gradient (size num_variables()), exact by forward-mode AD.
  double Cost(const double* x) const;
  void CostGradient(const double* x, double* gradient) const;
  /// The same gradient by central differences (step 1e-6 · max(1, |x_k|)): a reference for tests.
  void CostGradientByDifferences(const double* x, double* gradient) const;

  /// All constraint values and their extremisers at x.
  std::vector<ConstraintPoint> Constraints(const double* x) const;

  /// Sparsity of the Jacobian: (row, column) of every structural non-zero, row-major order.
  const std::vector<std::pair<int, int>>& jacobian_structure() const { return jacobian_structure_; }
  /// Jacobian values in jacobian_structure() order, at x with the extremisers `points` from
  /// Constraints(x) (Danskin: each row differentiated at its fixed extremiser).
  /// Exact: forward-mode AD (generic_flight.hpp) of each row's pointwise function.
  void Jacobian(const double* x, const std::vector<ConstraintPoint>& points, double* values) const;
  /// The same Jacobian by central differences of the pointwise functions (step 1e-6 ·
  /// max(1, |x_k|)): a reference for tests.
  void JacobianByDifferences(const double* x, const std::vector<ConstraintPoint>& points, double* values) const;

  /// Sparsity of the Hessian of the Lagrangian: (row ≥ column) entries.
  const std::vector<std::pair<int, int>>& hessian_structure() const { return hessian_structure_; }
  /// Values of ∇²(obj_factor J + Σ_r λ_r g_r) in hessian_structure() order, at x with `points`
  /// from Constraints(x). Each row's Hessian comes from second differences of its pointwise
  /// function in (variables, extremiser); an interior extremiser p* moves with x, so the row's
  /// Hessian is the envelope's, H_xx − H_xp H_pp⁻¹ H_px. Rows with |λ_r| ≤ kHessianMultiplierFloor
  /// are skipped (their curvature is negligible in the sum).
  /// `negative_curvature` w ∈ [0, 1] scales the negative eigenvalues of every term (each vehicle's
  /// cost term, each λ_r ∇²g_r) before the sum: w = 1 is the exact Hessian; w = 0 the sum of the
  /// terms' positive semi-definite parts, a convex model (see the solver's use in
  /// IpoptSettings::negative_curvature).
  void LagrangianHessian(const double* x, const std::vector<ConstraintPoint>& points, double obj_factor,
                         const double* lambda, double* values, double negative_curvature = 1.0) const;
  static constexpr double kHessianMultiplierFloor = 1e-9;

  /// Vehicle i's acceleration at the goal over its a_d_max, a_i(1) / a_d_max (world frame; any
  /// vehicle, with the flag or not) and, if asked, its Jacobian (3 × num_variables(), zero outside
  /// the vehicle's variables and T_d), exact by forward-mode AD.
  Eigen::Vector3d GoalAcceleration(int i, const double* x, Eigen::MatrixXd* jacobian = nullptr) const;
  /// The goal-acceleration rows' values (GoalAcceleration of each vehicle with zero_acceleration,
  /// in vehicle order) and, if asked, their Jacobian (rows × num_variables()): what the solver
  /// needs to put x exactly on a(1) = 0.
  Eigen::VectorXd GoalAccelerations(const double* x, Eigen::MatrixXd* jacobian = nullptr) const;

  /// What row r constrains, e.g. "vehicle 3 acceleration (piece 2)", "vehicle 2 goal acceleration x"
  /// or "vehicles 1-2 separation (piece 1)".
  std::string DescribeRow(int row) const;

  /// Planning-time segment of vehicle i for x.
  Segment MakeTransitionSegment(int i, const double* x) const;

 private:
  struct Vehicle {
    std::uint16_t id = 0;
    Eigen::Vector3d p_start = Eigen::Vector3d::Zero();
    Eigen::Vector3d p_goal = Eigen::Vector3d::Zero();
    double v_start = 0.0;
    double v_goal = 0.0;
    double course_start = 0.0;  // [rad] when given
    double course_goal = 0.0;
    double flight_path_start = 0.0;  // [rad]
    double flight_path_goal = 0.0;
    double length = 1.0;        // L_i [m]
    bool zero_acceleration = false;  // goal reached with a(T_d) = 0 (goal-acceleration rows)
    Eigen::Matrix3d R_WL = Eigen::Matrix3d::Identity();
    mission::Limits limits;
    VehicleVariables index;
  };

  enum class RowKind { kTheta, kSpeed, kAcceleration, kGoalAcceleration, kSeparation };
  /// A variable a row depends on: vehicle `slot` (0: the row's vehicle or the pair's first, 1: the
  /// pair's second)'s local variable `local` (index into VehicleVariables::all), or the common
  /// duration (slot −1).
  struct Coordinate {
    int x_index = 0;
    int slot = 0;
    int local = 0;
  };
  struct Row {
    RowKind kind = RowKind::kTheta;
    int vehicle = 0;  // kTheta/kSpeed/kAcceleration/kGoalAcceleration
    int pair = 0;     // kSeparation
    int piece = 0;    // which sub-interval (spatial: piece_a * 2 + piece_b); kGoalAcceleration: the component
    std::vector<Coordinate> coordinates;  // ascending x_index (the Jacobian row's columns)
  };
  struct FlightSet;  // a vehicle's flights at x and at perturbed x (transition_problem.cpp)
  struct Perturbation {
    int coordinate = -1;  // index into the row's coordinates, then its parameters; −1: none
    int sign = 0;
  };

  generic::FlightConstants Constants(int i) const;
  /// Vehicle i's flight with derivatives in its local coordinates (its variables in
  /// VehicleVariables::all order, then T_d).
  generic::Flight<generic::Dual> DualFlight(int i, const double* x) const;
  FlightSet BuildFlightSet(int i, const double* x, double step, bool pairs) const;
  /// body(k) for k = 0 .. count − 1 on up to options_.threads threads (OpenMP), in any order.
  template <typename F>
  void ForEachIndex(int count, const F& body) const;
  Eigen::MatrixXd PairRowHessian(const Row& row, const ConstraintPoint& point, const std::vector<FlightSet>& sets,
                                 int parameters, const std::vector<double>& steps) const;
  double RowValue(const Row& row, const ConstraintPoint& point, const std::vector<FlightSet>& sets,
                  Perturbation a, Perturbation b, bool projected, double parameter_step) const;

  std::vector<Vehicle> vehicles_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<Row> rows_;
  std::vector<std::pair<int, int>> jacobian_structure_;
  std::vector<std::pair<int, int>> hessian_structure_;
  std::vector<int> hessian_position_;  // n × n: position of (r, c), r ≥ c, in hessian_structure_
  mission::Deconfliction deconfliction_;
  mission::Cost cost_;
  double E_d_ = 2.0;
  double reference_duration_ = 1.0;
  double total_length_ = 1.0;
  int num_variables_ = 1;
  int vehicle_rows_ = 0;
  std::vector<int> vehicle_row_;  // first row of each vehicle, then vehicle_rows_
  int rows_per_pair_ = 0;
  TransitionProblemOptions options_;
};

}  // namespace fleet::planner
