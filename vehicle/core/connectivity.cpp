#include "vehicle/core/connectivity.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace fleet::vehicle {

namespace {

int IndexOf(const std::vector<std::uint16_t>& ids, std::uint16_t id) {
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] == id) return static_cast<int>(i);
  }
  return -1;
}

void CheckSchedule(const GraphSchedule& schedule) {
  if (schedule.pieces.empty()) throw std::invalid_argument("GraphSchedule: no pieces");
  const Eigen::Index n = schedule.pieces.front().adjacency.rows();
  if (!std::isfinite(schedule.period) || schedule.period < 0.0) {
    throw std::invalid_argument("GraphSchedule: period = " + std::to_string(schedule.period) +
                                " (must be finite and >= 0)");
  }
  if (schedule.pieces.front().start != 0.0) {
    throw std::invalid_argument("GraphSchedule: pieces[0].start = " +
                                std::to_string(schedule.pieces.front().start) + " (must be 0)");
  }
  for (std::size_t k = 0; k < schedule.pieces.size(); ++k) {
    const GraphPiece& piece = schedule.pieces[k];
    const std::string where = "GraphSchedule: pieces[" + std::to_string(k) + "]";
    if (piece.adjacency.rows() != n || piece.adjacency.cols() != n) {
      throw std::invalid_argument(where + ".adjacency is not " + std::to_string(n) + "x" + std::to_string(n));
    }
    if (!piece.adjacency.allFinite() || (piece.adjacency.array() < 0.0).any() ||
        !(piece.adjacency == piece.adjacency.transpose())) {
      throw std::invalid_argument(where + ".adjacency must be finite, >= 0 and symmetric");
    }
    if (!std::isfinite(piece.start) || (k > 0 && piece.start < schedule.pieces[k - 1].start)) {
      throw std::invalid_argument(where + ".start = " + std::to_string(piece.start) +
                                  " (must be finite and non-decreasing)");
    }
    if (schedule.period > 0.0 && piece.start >= schedule.period) {
      throw std::invalid_argument(where + ".start = " + std::to_string(piece.start) +
                                  " (must be < period = " + std::to_string(schedule.period) + ")");
    }
  }
}

// ∫_0^x L(τ) dτ for the schedule, x ≥ 0, exact over the pieces.
/// min over the window starts t of λ_min((1/(N T)) Q (∫_0^{t+T} L − ∫_0^t L) Qᵀ)  (Eq. 23), for
/// `integral(x)` = ∫_0^x L; ≥ 0 (the exact value is, L ⪰ 0: rounding below it is dropped).
/// λ_min((1/(N T)) Q (∫_0^{t+T} L − ∫_0^t L) Qᵀ) of one window, from its two integrals (Eq. 23).
double WindowLevel(const Eigen::MatrixXd& q, int n, double T, const Eigen::MatrixXd& to, const Eigen::MatrixXd& from) {
  const Eigen::MatrixXd m = q * (to - from) * q.transpose() / (n * T);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(m, Eigen::EigenvaluesOnly);
  return solver.eigenvalues()(0);
}

template <class Integral>
double MinOverWindows(const Eigen::MatrixXd& q, int n, double T, const std::vector<double>& starts,
                      const Integral& integral) {
  double mu = std::numeric_limits<double>::infinity();
  for (const double t : starts) mu = std::min(mu, WindowLevel(q, n, T, integral(t + T), integral(t)));
  return std::max(0.0, mu);
}

class LaplacianIntegral {
 public:
  explicit LaplacianIntegral(const GraphSchedule& schedule) : schedule_(schedule) {
    const std::size_t count = schedule.pieces.size();
    laplacians_.reserve(count);
    durations_.resize(count);
    for (std::size_t k = 0; k < count; ++k) {
      laplacians_.push_back(Laplacian(schedule.pieces[k].adjacency));
      const double end = k + 1 < count ? schedule.pieces[k + 1].start
                         : schedule.period > 0.0 ? schedule.period
                                                 : std::numeric_limits<double>::infinity();
      durations_[k] = end - schedule.pieces[k].start;
    }
    if (schedule.period > 0.0) one_period_ = Partial(schedule.period);
  }

  Eigen::MatrixXd operator()(double x) const {
    if (schedule_.period > 0.0) {
      const double cycles = std::floor(x / schedule_.period);
      const double rest = std::max(0.0, x - cycles * schedule_.period);
      return cycles * one_period_ + Partial(std::min(rest, schedule_.period));
    }
    return Partial(x);
  }

 private:
  Eigen::MatrixXd Partial(double x) const {
    const Eigen::Index n = laplacians_.front().rows();
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t k = 0; k < laplacians_.size(); ++k) {
      const double overlap = std::clamp(x - schedule_.pieces[k].start, 0.0, durations_[k]);
      if (overlap > 0.0) sum += overlap * laplacians_[k];
    }
    return sum;
  }

  const GraphSchedule& schedule_;
  std::vector<Eigen::MatrixXd> laplacians_;
  std::vector<double> durations_;
  Eigen::MatrixXd one_period_;
};

void CheckRateArguments(double a, double b, double T) {
  if (!std::isfinite(a) || a <= 0.0 || !std::isfinite(b) || b <= 0.0) {
    throw std::invalid_argument("coordination gains a = " + std::to_string(a) + ", b = " +
                                std::to_string(b) + " (must be finite and > 0)");
  }
  if (!std::isfinite(T) || T <= 0.0) {
    throw std::invalid_argument("window T = " + std::to_string(T) + " (must be finite and > 0)");
  }
}

}  // namespace

std::optional<std::string> CheckTopology(const Topology& topology,
                                         const std::vector<std::uint16_t>& ids) {
  for (std::size_t i = 0; i < ids.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (ids[i] == ids[j]) return "vehicle id " + std::to_string(ids[i]) + " given twice";
    }
  }
  if (topology.kind != Topology::Kind::kEdges) return std::nullopt;
  for (std::size_t e = 0; e < topology.edges.size(); ++e) {
    const auto [i, j] = topology.edges[e];
    const std::string edge = "edges[" + std::to_string(e) + "] = [" + std::to_string(i) + ", " +
                             std::to_string(j) + "]";
    if (IndexOf(ids, i) < 0 || IndexOf(ids, j) < 0) return edge + ": no vehicle has this id";
    if (i == j) return edge + ": a link must join two different vehicles";
  }
  return std::nullopt;
}

Eigen::MatrixXd AdjacencyMatrix(const Topology& topology,
                                const std::vector<std::uint16_t>& ids) {
  if (auto why = CheckTopology(topology, ids)) throw std::invalid_argument("topology: " + *why);
  const int n = static_cast<int>(ids.size());
  Eigen::MatrixXd adjacency = Eigen::MatrixXd::Zero(n, n);
  std::vector<int> by_id(static_cast<std::size_t>(n));
  std::iota(by_id.begin(), by_id.end(), 0);
  std::sort(by_id.begin(), by_id.end(), [&](int l, int r) { return ids[l] < ids[r]; });
  auto link = [&](int i, int j) {
    if (i == j) return;
    adjacency(i, j) = 1.0;
    adjacency(j, i) = 1.0;
  };
  using Kind = Topology::Kind;
  switch (topology.kind) {
    case Kind::kAllToAll:
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < i; ++j) link(i, j);
      }
      break;
    case Kind::kRing:
    case Kind::kLine: {
      const int links = topology.kind == Kind::kRing && n > 2 ? n : n - 1;
      for (int k = 0; k < links; ++k) link(by_id[k], by_id[(k + 1) % n]);
      break;
    }
    case Kind::kEdges:
      for (const auto& [i, j] : topology.edges) link(IndexOf(ids, i), IndexOf(ids, j));
      break;
  }
  return adjacency;
}

Eigen::MatrixXd Laplacian(const Eigen::MatrixXd& adjacency) {
  Eigen::MatrixXd laplacian = -adjacency;
  laplacian.diagonal() = adjacency.rowwise().sum() - adjacency.diagonal();
  return laplacian;
}

Eigen::MatrixXd ConsensusProjector(int n) {
  if (n < 1) throw std::invalid_argument("ConsensusProjector: n = " + std::to_string(n) + " (must be >= 1)");
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(n - 1, n);
  for (int k = 1; k < n; ++k) {
    const double scale = 1.0 / std::sqrt(static_cast<double>(k) * (k + 1));
    q.row(k - 1).head(k).setConstant(scale);
    q(k - 1, k) = -k * scale;
  }
  return q;
}

GraphSchedule GraphScheduleFromNetwork(const NetworkSpec& network,
                                       const std::vector<std::uint16_t>& ids) {
  if (ids.empty()) throw std::invalid_argument("network: no vehicles");
  if (!std::isfinite(network.loss) || network.loss < 0.0 || network.loss > 1.0) {
    throw std::invalid_argument("network.loss = " + std::to_string(network.loss) + " (must be in [0, 1])");
  }
  if (!std::isfinite(network.switch_period) || network.switch_period < 0.0) {
    throw std::invalid_argument("network.switch_period = " + std::to_string(network.switch_period) +
                                " (must be finite and >= 0)");
  }
  const double weight = 1.0 - network.loss;
  GraphSchedule schedule;
  if (network.schedule.empty() || network.schedule.front().at > 0.0) {
    schedule.pieces.push_back({0.0, weight * AdjacencyMatrix(network.topology, ids)});
  }
  for (std::size_t i = 0; i < network.schedule.size(); ++i) {
    const ScheduleEntry& entry = network.schedule[i];
    const std::string where = "network.schedule[" + std::to_string(i) + "]";
    if (!std::isfinite(entry.at) || entry.at < 0.0 || (i > 0 && entry.at < network.schedule[i - 1].at)) {
      throw std::invalid_argument(where + ".at = " + std::to_string(entry.at) +
                                  " (must be finite, >= 0 and non-decreasing)");
    }
    if (network.switch_period > 0.0 && entry.at >= network.switch_period) {
      throw std::invalid_argument(where + ".at = " + std::to_string(entry.at) +
                                  " (must be < switch_period = " +
                                  std::to_string(network.switch_period) + ", else it never applies)");
    }
    if (auto why = CheckTopology(entry.topology, ids)) {
      throw std::invalid_argument(where + ".topology: " + *why);
    }
    schedule.pieces.push_back({entry.at, weight * AdjacencyMatrix(entry.topology, ids)});
  }
  schedule.period = network.schedule.empty() ? 0.0 : network.switch_period;
  return schedule;
}

double PeLevel(const GraphSchedule& schedule, double T) {
  CheckSchedule(schedule);
  if (!std::isfinite(T) || T <= 0.0) {
    throw std::invalid_argument("PeLevel: T = " + std::to_string(T) + " (must be finite and > 0)");
  }
  const int n = schedule.size();
  if (n < 2) return 1.0;
  const Eigen::MatrixXd q = ConsensusProjector(n);
  const LaplacianIntegral integral(schedule);

  std::vector<double> starts{0.0};
  const double period = schedule.period;
  for (const GraphPiece& piece : schedule.pieces) {
    starts.push_back(piece.start);
    if (period > 0.0) {
      const double shifted = piece.start - T;
      starts.push_back(std::max(0.0, shifted - std::floor(shifted / period) * period));
    } else if (piece.start - T >= 0.0 && piece.start - T <= schedule.pieces.back().start) {
      starts.push_back(piece.start - T);
    }
  }

  return MinOverWindows(q, n, T, starts, integral);
}

double PeLevelWithin(const GraphSchedule& schedule, double T, double horizon) {
  CheckSchedule(schedule);
  if (schedule.period > 0.0) throw std::invalid_argument("PeLevelWithin: the schedule must not be periodic");
  if (!std::isfinite(T) || T <= 0.0 || !std::isfinite(horizon) || horizon < T) {
    throw std::invalid_argument("PeLevelWithin: T = " + std::to_string(T) + ", horizon = " + std::to_string(horizon) +
                                " (must be finite with horizon >= T > 0)");
  }
  StreamingPeLevel level(schedule.size(), T);
  for (const GraphPiece& piece : schedule.pieces) level.Add(piece.start, piece.adjacency);
  return level.Finish(horizon);
}

StreamingPeLevel::StreamingPeLevel(int n, double T) : n_(n), T_(T) {
  if (n < 1 || !std::isfinite(T) || T <= 0.0) {
    throw std::invalid_argument("StreamingPeLevel: n = " + std::to_string(n) + ", T = " + std::to_string(T) +
                                " (need n >= 1 and a finite T > 0)");
  }
  q_ = ConsensusProjector(n);
  sum_ = Eigen::MatrixXd::Zero(n, n);
  mu_ = std::numeric_limits<double>::infinity();
}

void StreamingPeLevel::Add(double start, const Eigen::MatrixXd& adjacency) {
  const std::string where = "StreamingPeLevel: piece at " + std::to_string(start);
  if (adjacency.rows() != n_ || adjacency.cols() != n_) {
    throw std::invalid_argument(where + ": adjacency is not " + std::to_string(n_) + "x" + std::to_string(n_));
  }
  if (!adjacency.allFinite() || (adjacency.array() < 0.0).any() || !(adjacency == adjacency.transpose())) {
    throw std::invalid_argument(where + ": adjacency must be finite, >= 0 and symmetric");
  }
  if (!std::isfinite(start) || (!started_ && start != 0.0) || (started_ && start < pieces_.back().start)) {
    throw std::invalid_argument(where + " (the first must start at 0, the others at finite, non-decreasing starts)");
  }
  if (started_) sum_ += (start - pieces_.back().start) * pieces_.back().laplacian;
  pieces_.push_back({start, Laplacian(adjacency), sum_});
  const auto later = std::greater<double>();  // min-heap
  // The candidates of PeLevelWithin: 0, every piece start and every start − T (those inside
  // (0, horizon − T) at Finish; the ones evaluated before it lie inside by construction).
  if (!started_) {
    pending_.push_back(0.0);
    std::push_heap(pending_.begin(), pending_.end(), later);
  }
  started_ = true;
  for (const double t : {start, start - T_}) {
    if (!(t > 0.0)) continue;
    pending_.push_back(t);
    std::push_heap(pending_.begin(), pending_.end(), later);
  }
  if (n_ < 2) return;
  // A window ending before this start is known for good: no later piece starts inside it.
  while (!pending_.empty() && pending_.front() + T_ < start) {
    mu_ = std::min(mu_, Level(pending_.front()));
    std::pop_heap(pending_.begin(), pending_.end(), later);
    pending_.pop_back();
  }
  // Every window still to evaluate starts at or after start − T (pending ones: not before it;
  // later pieces' candidates: later still); keep the piece holding there and the ones after.
  const double lower = start - T_;
  std::size_t drop = 0;
  while (drop + 1 < pieces_.size() && pieces_[drop + 1].start <= lower) ++drop;
  if (drop > 0) pieces_.erase(pieces_.begin(), pieces_.begin() + static_cast<std::ptrdiff_t>(drop));
}

Eigen::MatrixXd StreamingPeLevel::Integral(double x) const {
  const auto it = std::upper_bound(pieces_.begin(), pieces_.end(), x,
                                   [](double value, const Piece& piece) { return value < piece.start; });
  const Piece& piece = it == pieces_.begin() ? pieces_.front() : *(it - 1);
  return piece.prefix + (x - piece.start) * piece.laplacian;
}

double StreamingPeLevel::Level(double t) const { return WindowLevel(q_, n_, T_, Integral(t + T_), Integral(t)); }

double StreamingPeLevel::Finish(double horizon) const {
  if (!started_) throw std::invalid_argument("StreamingPeLevel: no pieces");
  if (!std::isfinite(horizon) || horizon < T_ || horizon < pieces_.back().start) {
    throw std::invalid_argument("StreamingPeLevel: horizon = " + std::to_string(horizon) + " (must be finite, >= T = " +
                                std::to_string(T_) + " and >= the last start " + std::to_string(pieces_.back().start) +
                                ")");
  }
  if (n_ < 2) return 1.0;
  const double last_start = horizon - T_;
  double mu = std::min(mu_, Level(last_start));
  for (const double t : pending_) {
    if (t == 0.0 || t < last_start) mu = std::min(mu, Level(t));
  }
  return std::max(0.0, mu);
}

double GuaranteedRate(double a, double b, int n, double T, double mu) {
  CheckRateArguments(a, b, T);
  const double k = a / b * n;
  return k * mu / (T * (1.0 + k * T) * (1.0 + k * T));
}

ConnectivityEstimate EvaluateWindow(const GraphSchedule& schedule, double a, double b, double T) {
  CheckRateArguments(a, b, T);
  ConnectivityEstimate estimate;
  estimate.T = T;
  estimate.mu = PeLevel(schedule, T);
  estimate.rate = GuaranteedRate(a, b, schedule.size(), T, estimate.mu);
  return estimate;
}

ConnectivityEstimate ChooseWindow(const GraphSchedule& schedule, double a, double b, double T_min,
                                  double T_max, int grid_points) {
  if (!std::isfinite(T_min) || T_min <= 0.0 || !std::isfinite(T_max) || T_max < T_min || grid_points < 2) {
    throw std::invalid_argument("ChooseWindow: T_min = " + std::to_string(T_min) + ", T_max = " +
                                std::to_string(T_max) + ", grid_points = " +
                                std::to_string(grid_points) + " (need 0 < T_min <= T_max, >= 2 points)");
  }
  ConnectivityEstimate best;
  best.rate = -1.0;
  for (int k = 0; k < grid_points; ++k) {
    const double T = T_min * std::pow(T_max / T_min, static_cast<double>(k) / (grid_points - 1));
    const ConnectivityEstimate estimate = EvaluateWindow(schedule, a, b, T);
    if (estimate.rate > best.rate) best = estimate;
  }
  return best;
}

ConnectivityEstimate ChooseWindow(const GraphSchedule& schedule, double a, double b) {
  CheckSchedule(schedule);
  double tau = 1.0;
  if (schedule.period > 0.0) {
    tau = schedule.period;
  } else if (schedule.pieces.back().start > 0.0) {
    tau = schedule.pieces.back().start;
  }
  ConnectivityEstimate best = ChooseWindow(schedule, a, b, 0.1 * tau, 4.0 * tau);
  const ConnectivityEstimate at_tau = EvaluateWindow(schedule, a, b, tau);
  if (at_tau.rate > best.rate) best = at_tau;
  return best;
}

}  // namespace fleet::vehicle
