#pragma once
/// Graph tools for the communication network of the time coordination: adjacency matrices of
/// the mission-file topologies, Laplacians, and the PE-like connectivity condition (Eq. 23)
/// with the guaranteed convergence rate ("Convergence properties").
/// Analysis code for start-up, tools and tests: allocates, may throw std::invalid_argument.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vehicle/core/network_spec.hpp"

namespace fleet::vehicle {

/// Why `topology` cannot be built on the vehicles `ids` (unique ids; an edge naming an unknown
/// id or joining a vehicle to itself), or nullopt if it can.
std::optional<std::string> CheckTopology(const Topology& topology,
                                         const std::vector<std::uint16_t>& ids);

/// The symmetric 0/1 adjacency matrix of `topology` over the vehicles `ids`; row/column k is
/// ids[k] (in the order given). all_to_all: every pair; ring: consecutive ids in increasing id
/// order, closed (for 2 vehicles the single link, for 1 none); line: the same, open; edges: the
/// listed undirected links. Throws std::invalid_argument if CheckTopology fails.
Eigen::MatrixXd AdjacencyMatrix(const Topology& topology,
                                const std::vector<std::uint16_t>& ids);

/// Graph Laplacian L = D − A of a symmetric non-negative (weighted) adjacency matrix.
Eigen::MatrixXd Laplacian(const Eigen::MatrixXd& adjacency);

/// Q ∈ R^{(N−1)×N} with Q 1_N = 0 and Q Qᵀ = I_{N−1} (Eq. 23): the normalised Helmert rows,
/// row k (k = 1..N−1) = (1, …, 1, −k, 0, …, 0) / √(k(k+1)) with k ones. N ≥ 1.
Eigen::MatrixXd ConsensusProjector(int n);

/// A piecewise-constant communication graph: pieces[k] holds from pieces[k].start until the
/// next piece's start. period > 0: the pattern repeats every period (pieces cover [0, period),
/// the last piece until period); period = 0: the last piece holds forever.
struct GraphPiece {
  double start = 0.0;         ///< [s], pieces[0].start = 0, non-decreasing
  Eigen::MatrixXd adjacency;  ///< N×N symmetric, weights in [0, 1] (expected delivery ratio)
};
struct GraphSchedule {
  std::vector<GraphPiece> pieces;
  double period = 0.0;  ///< [s], ≥ 0
  int size() const { return pieces.empty() ? 0 : static_cast<int>(pieces.front().adjacency.rows()); }
};

/// The graph schedule the fault model applies for `network` (same rules as
/// NetworkFaultModel: within each cycle, before the first schedule entry the base topology
/// holds; entries replace it at their `at`), every link weighted by the expected delivery
/// ratio 1 − loss (the expected Laplacian is (1 − p) L). Throws like NetworkFaultModel.
GraphSchedule GraphScheduleFromNetwork(const NetworkSpec& network,
                                       const std::vector<std::uint16_t>& ids);

/// The PE level (Eq. 23) for the window length T > 0 [s]:
///   μ(T) = min_t λ_min( (1/(N T)) ∫_t^{t+T} Q L(τ) Qᵀ dτ ),
/// over window starts t in [0, period) (periodic) or t ≥ 0. The integral is exact over the
/// pieces. Exact minimum: between the t at which t or t+T meets a piece boundary the integral
/// is affine in t and λ_min of an affine symmetric matrix is concave, so the minimum is at one
/// of those t. μ ∈ [0, 1] for 0/1 weights (1 for all-to-all). N = 1: 1 (vacuous).
double PeLevel(const GraphSchedule& schedule, double T);

/// The same μ(T) for a recorded, non-periodic schedule (pieces[0].start = 0, the last piece
/// until `horizon`), over the window starts t in [0, horizon − T] only: the windows that lie
/// inside what was recorded. The same exact minimisation; prefix integrals keep it
/// O(P log P) for the thousands of pieces P of a recording. Throws std::invalid_argument unless
/// the schedule is valid and non-periodic and horizon ≥ T > 0.
double PeLevelWithin(const GraphSchedule& schedule, double T, double horizon);

/// PeLevelWithin fed one piece at a time, as a recording grows (the recorder's measured μ of a
/// run of any length). A window start is evaluated once the pieces over its window are known
/// (a piece starting after the window's end has arrived), and only the pieces a later window
/// can still reach are kept, those of about the last T seconds: memory is bounded by T, not by
/// the recording. The candidates and the arithmetic are PeLevelWithin's (which is built on it).
class StreamingPeLevel {
 public:
  /// n ≥ 1 vehicles, window T > 0 [s]; throws std::invalid_argument otherwise.
  StreamingPeLevel(int n, double T);
  /// The next piece, from `start` [s]: the first at 0, then non-decreasing; n×n, finite, ≥ 0,
  /// symmetric. Throws std::invalid_argument otherwise, and the piece is not taken.
  void Add(double start, const Eigen::MatrixXd& adjacency);
  /// μ(T) over the window starts in [0, horizon − T], the last piece holding until `horizon`.
  /// Throws std::invalid_argument without pieces, or unless horizon is finite, ≥ T and ≥ the
  /// last piece's start.
  double Finish(double horizon) const;
  std::size_t pieces() const { return pieces_.size(); }  ///< kept now (bounded by T)

 private:
  struct Piece {
    double start = 0.0;
    Eigen::MatrixXd laplacian;
    Eigen::MatrixXd prefix;  ///< ∫_0^start L
  };
  Eigen::MatrixXd Integral(double x) const;  ///< ∫_0^x L over the kept pieces
  double Level(double t) const;              ///< λ_min of the window [t, t + T] (Eq. 23)

  int n_ = 0;
  double T_ = 0.0;
  Eigen::MatrixXd q_;
  std::vector<Piece> pieces_;    // kept, in start order (the oldest dropped from the front)
  std::vector<double> pending_;  // window starts not yet evaluated: a min-heap
  Eigen::MatrixXd sum_;          // ∫_0^{last start} L
  double mu_ = 0.0;              // min over the evaluated windows (+∞ before any)
  bool started_ = false;
};

/// The guaranteed exponential rate of the coordination errors ("Convergence properties"):
///   (a/b) N μ / (T (1 + (a/b) N T)²)  [1/s].
/// For fixed T, μ it is largest, μ/(4T²), at a/b = 1/(N T).
double GuaranteedRate(double a, double b, int n, double T, double mu);

struct ConnectivityEstimate {
  double T = 0.0;     ///< window [s]
  double mu = 0.0;    ///< μ(T)
  double rate = 0.0;  ///< guaranteed rate [1/s]
};

/// {T, μ(T), GuaranteedRate(a, b, N, T, μ(T))}.
ConnectivityEstimate EvaluateWindow(const GraphSchedule& schedule, double a, double b, double T);

/// The T with the largest guaranteed rate over a geometric grid of grid_points ≥ 2 values in
/// [T_min, T_max] (0 < T_min ≤ T_max); ties go to the smaller T.
ConnectivityEstimate ChooseWindow(const GraphSchedule& schedule, double a, double b, double T_min,
                                  double T_max, int grid_points = 64);

/// The same over [τ/10, 4τ] plus τ itself, τ the schedule period, else the last switch time,
/// else 1 s. (For a graph connected at all times the bound grows without limit as T → 0: the
/// grid floor then sets T.)
ConnectivityEstimate ChooseWindow(const GraphSchedule& schedule, double a, double b);

}  // namespace fleet::vehicle
