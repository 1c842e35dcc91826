#include "vehicle/core/network_fault_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "vehicle/core/connectivity.hpp"

namespace fleet::vehicle {

namespace {

// Schedule times are compared with tick times k·dt_ctrl; a switch at 4.0 s must happen at
// tick 400 even though 400 · 0.01 rounds to 3.9999999999999996.
constexpr double kTickTolerance = 1e-6;  // [fraction of dt_ctrl]

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

bool ValidLoss(double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; }

std::vector<unsigned char> ToFlags(const Eigen::MatrixXd& adjacency) {
  std::vector<unsigned char> flags(static_cast<std::size_t>(adjacency.size()));
  const Eigen::Index n = adjacency.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      flags[static_cast<std::size_t>(i * n + j)] = adjacency(i, j) != 0.0 ? 1 : 0;
    }
  }
  return flags;
}

}  // namespace

NetworkFaultModel::NetworkFaultModel(const NetworkSpec& spec,
                                     std::vector<std::uint16_t> vehicle_ids, double dt_ctrl)
    : spec_(spec), vehicle_ids_(std::move(vehicle_ids)), dt_ctrl_(dt_ctrl) {
  if (!std::isfinite(dt_ctrl_) || dt_ctrl_ <= 0.0) {
    throw std::invalid_argument("NetworkFaultModel: dt_ctrl = " + std::to_string(dt_ctrl_) +
                                " (must be finite and > 0)");
  }
  if (spec_.delay_ticks < 0) {
    throw std::invalid_argument("network.delay_ticks = " + std::to_string(spec_.delay_ticks) +
                                " (must be >= 0)");
  }
  if (!std::isfinite(spec_.neighbor_timeout) || spec_.neighbor_timeout <= 0.0) {
    throw std::invalid_argument("network.neighbor_timeout = " + std::to_string(spec_.neighbor_timeout) +
                                " (must be finite and > 0)");
  }
  if (auto why = CheckTopology(spec_.topology, vehicle_ids_)) {
    throw std::invalid_argument("network.topology: " + *why);
  }
  index_ = VehicleIndex(vehicle_ids_);
  // The remaining checks (loss, schedule times and topologies, switch_period) are the graph
  // schedule's; building it once here keeps the two views of the network in step.
  (void)GraphScheduleFromNetwork(spec_, vehicle_ids_);

  adjacency_.push_back(ToFlags(AdjacencyMatrix(spec_.topology, vehicle_ids_)));
  for (const ScheduleEntry& entry : spec_.schedule) {
    adjacency_.push_back(ToFlags(AdjacencyMatrix(entry.topology, vehicle_ids_)));
  }
  max_delay_ticks_ = spec_.delay_ticks;
}

int NetworkFaultModel::ScheduledTopology(std::uint64_t tick) const {
  if (spec_.schedule.empty()) return 0;
  const double tolerance = kTickTolerance * dt_ctrl_;
  double t = static_cast<double>(tick) * dt_ctrl_;
  if (spec_.switch_period > 0.0) {
    const double cycles = std::floor((t + tolerance) / spec_.switch_period);
    t = std::max(0.0, t - cycles * spec_.switch_period);
  }
  int active = 0;
  for (std::size_t i = 0; i < spec_.schedule.size(); ++i) {
    if (spec_.schedule[i].at <= t + tolerance) active = static_cast<int>(i) + 1;
  }
  return active;
}

NetworkFaultModel::LinkState NetworkFaultModel::Link(int from, int to, std::uint64_t tick) const {
  int topology = ScheduledTopology(tick);
  bool cut = false;
  double loss = spec_.loss;
  for (const Change& change : changes_) {
    if (change.tick > tick) break;
    const bool this_link = change.from == from && change.to == to;
    switch (change.kind) {
      case ChangeKind::kLoss: loss = change.value; break;
      case ChangeKind::kLinkLoss: if (this_link) loss = change.value; break;
      case ChangeKind::kCut: if (this_link) cut = true; break;
      case ChangeKind::kRestore: if (this_link) cut = false; break;
      case ChangeKind::kTopology: topology = change.integer; break;
      case ChangeKind::kDelay: break;
    }
  }
  LinkState state;
  state.up = from != to && !cut && Adjacent(topology, from, to);
  state.loss = loss;
  return state;
}

bool NetworkFaultModel::Delivered(std::uint16_t from, std::uint16_t to, std::uint64_t tick) const {
  const int i = IndexOf(from);
  const int j = IndexOf(to);
  if (i < 0 || j < 0) return false;
  const LinkState link = Link(i, j, tick);
  return link.up && !(LossDraw(spec_.seed, from, to, tick) < link.loss);
}

bool NetworkFaultModel::LinkUp(std::uint16_t from, std::uint16_t to, std::uint64_t tick) const {
  const int i = IndexOf(from);
  const int j = IndexOf(to);
  return i >= 0 && j >= 0 && Link(i, j, tick).up;
}

double NetworkFaultModel::LinkLoss(std::uint16_t from, std::uint16_t to, std::uint64_t tick) const {
  const int i = IndexOf(from);
  const int j = IndexOf(to);
  if (i < 0 || j < 0) return std::numeric_limits<double>::quiet_NaN();
  return Link(i, j, tick).loss;
}

double NetworkFaultModel::LossDraw(std::uint64_t seed, std::uint16_t from, std::uint16_t to,
                                   std::uint64_t tick) {
  std::uint64_t h = SplitMix64(seed);
  h = SplitMix64(h ^ ((static_cast<std::uint64_t>(from) << 16) | to));
  h = SplitMix64(h ^ tick);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

int NetworkFaultModel::DelayTicks(std::uint64_t sent_tick) const {
  int delay = spec_.delay_ticks;
  for (const Change& change : changes_) {
    if (change.tick > sent_tick) break;
    if (change.kind == ChangeKind::kDelay) delay = change.integer;
  }
  return delay;
}

std::uint64_t NetworkFaultModel::UsableTick(std::uint64_t sent_tick) const {
  return sent_tick + static_cast<std::uint64_t>(DelayTicks(sent_tick)) + 1;
}

std::vector<std::uint16_t> NetworkFaultModel::Neighbours(std::uint16_t id, std::uint64_t tick) const {
  std::vector<std::uint16_t> neighbours;
  for (const std::uint16_t from : vehicle_ids_) {
    if (LinkUp(from, id, tick)) neighbours.push_back(from);
  }
  return neighbours;
}

void NetworkFaultModel::AddChange(const Change& change) {
  // After every change with the same tick: calls on one tick apply in call order.
  const auto at = std::upper_bound(changes_.begin(), changes_.end(), change.tick,
                                   [](std::uint64_t tick, const Change& c) { return tick < c.tick; });
  changes_.insert(at, change);
}

bool NetworkFaultModel::SetLoss(double p, std::uint64_t from_tick) {
  if (!ValidLoss(p)) return false;
  Change change;
  change.tick = from_tick;
  change.kind = ChangeKind::kLoss;
  change.value = p;
  AddChange(change);
  return true;
}

bool NetworkFaultModel::SetLinkLoss(std::uint16_t from, std::uint16_t to, double p,
                                    std::uint64_t from_tick) {
  const int i = IndexOf(from);
  const int j = IndexOf(to);
  if (!ValidLoss(p) || i < 0 || j < 0 || i == j) return false;
  Change change;
  change.tick = from_tick;
  change.kind = ChangeKind::kLinkLoss;
  change.from = i;
  change.to = j;
  change.value = p;
  AddChange(change);
  return true;
}

bool NetworkFaultModel::CutLink(std::uint16_t from, std::uint16_t to, std::uint64_t from_tick) {
  const int i = IndexOf(from);
  const int j = IndexOf(to);
  if (i < 0 || j < 0 || i == j) return false;
  Change change;
  change.tick = from_tick;
  change.kind = ChangeKind::kCut;
  change.from = i;
  change.to = j;
  AddChange(change);
  return true;
}

bool NetworkFaultModel::RestoreLink(std::uint16_t from, std::uint16_t to, std::uint64_t from_tick) {
  const int i = IndexOf(from);
  const int j = IndexOf(to);
  if (i < 0 || j < 0 || i == j) return false;
  Change change;
  change.tick = from_tick;
  change.kind = ChangeKind::kRestore;
  change.from = i;
  change.to = j;
  AddChange(change);
  return true;
}

bool NetworkFaultModel::SetTopology(const Topology& topology, std::uint64_t from_tick) {
  if (CheckTopology(topology, vehicle_ids_)) return false;
  adjacency_.push_back(ToFlags(AdjacencyMatrix(topology, vehicle_ids_)));
  Change change;
  change.tick = from_tick;
  change.kind = ChangeKind::kTopology;
  change.integer = static_cast<int>(adjacency_.size()) - 1;
  AddChange(change);
  return true;
}

bool NetworkFaultModel::SetDelay(int ticks, std::uint64_t from_tick) {
  if (ticks < 0) return false;
  Change change;
  change.tick = from_tick;
  change.kind = ChangeKind::kDelay;
  change.integer = ticks;
  AddChange(change);
  max_delay_ticks_ = std::max(max_delay_ticks_, ticks);
  return true;
}

}  // namespace fleet::vehicle
