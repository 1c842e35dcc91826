#include "simulator/core/obstacle_field.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "simulator/core/sensor_model.hpp"

namespace fleet::sim {
namespace {

// Salts the obstacle sensor's seed: its stream must not repeat the state sensor's.
constexpr std::uint64_t kObstacleStreamSalt = 0x6F62737461636C65ULL;  // "obstacle"

std::string Key(std::size_t index, const char* key) {
  return "obstacles[" + std::to_string(index) + "]." + key;
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

std::uint64_t ObstacleStreamSeed(std::uint64_t seed, std::uint16_t vehicle_id) {
  return VehicleStreamSeed(seed ^ kObstacleStreamSalt, vehicle_id);
}

ObstacleField::ObstacleField(std::vector<ObstacleSpec> obstacles) : obstacles_(std::move(obstacles)) {
  std::set<std::uint16_t> ids;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    const ObstacleSpec& o = obstacles_[i];
    if (o.id == 0) {
      throw std::invalid_argument(Key(i, "id") + " = 0 (ids start at 1: 0 means no obstacle on the wire)");
    }
    if (!ids.insert(o.id).second) {
      throw std::invalid_argument(Key(i, "id") + " = " + std::to_string(o.id) + " (must be unique)");
    }
    if (!(o.radius > 0.0) || !std::isfinite(o.radius)) {
      throw std::invalid_argument(Key(i, "radius") + " = " + std::to_string(o.radius) + " (must be > 0)");
    }
    if (!Finite(o.position)) throw std::invalid_argument(Key(i, "position") + " is not finite");
    if (!Finite(o.velocity)) throw std::invalid_argument(Key(i, "velocity") + " is not finite");
    if (!(o.appear_at >= 0.0) || !std::isfinite(o.appear_at)) {
      throw std::invalid_argument(Key(i, "appear_at") + " = " + std::to_string(o.appear_at) + " (must be >= 0)");
    }
  }
}

ObstacleState ObstacleField::StateAt(std::size_t index, double t) const {
  const ObstacleSpec& o = obstacles_[index];
  ObstacleState s;
  s.id = o.id;
  s.radius = o.radius;
  s.present = t >= o.appear_at;
  if (s.present) {
    s.p_W = o.position + o.velocity * (t - o.appear_at);  // constant velocity from appear_at
    s.v_W = o.velocity;
  } else {
    s.p_W = o.position;
  }
  return s;
}

void ObstacleField::PresentAt(double t, std::vector<ObstacleState>* out) const {
  out->clear();
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    const ObstacleState s = StateAt(i, t);
    if (s.present) out->push_back(s);
  }
}

ObstacleSensor::ObstacleSensor(const ObstacleSensingSpec& spec, std::uint64_t seed, std::uint16_t vehicle_id,
                               std::size_t field_size)
    : spec_(spec), stream_seed_(ObstacleStreamSeed(seed, vehicle_id)), generator_(stream_seed_) {
  if (const std::optional<params::Violation> bad = params::Check(spec)) {
    throw std::invalid_argument("obstacle sensor: " + bad->key + bad->what);
  }
  if (spec.max_tracks == 0) throw std::invalid_argument("obstacle sensor: max_tracks = 0 (must be >= 1)");
  in_range_.reserve(field_size);
  tracks_.reserve(field_size);
}

const std::vector<ObstacleTrack>& ObstacleSensor::Sense(const ObstacleField& field, const Eigen::Vector3d& p_WB,
                                                        double t) {
  in_range_.clear();
  tracks_.clear();
  for (std::size_t i = 0; i < field.size(); ++i) {
    // Drawn first and one by one, for every obstacle: the stream never depends on the geometry.
    Eigen::Vector3d n_p, n_v;
    for (int k = 0; k < 3; ++k) n_p[k] = spec_.track_noise.position * normal_(generator_);
    for (int k = 0; k < 3; ++k) n_v[k] = spec_.track_noise.velocity * normal_(generator_);
    const ObstacleState s = field.StateAt(i, t);
    if (!s.present) continue;
    const double d = (p_WB - s.p_W).norm();
    if (!(d <= spec_.detection_range)) continue;  // Eq. (27), on the centre distance
    in_range_.emplace_back(d, tracks_.size());
    ObstacleTrack track;
    track.id = s.id;
    track.t = t;
    track.radius = s.radius;
    track.p_W = s.p_W + n_p;
    track.v_W = s.v_W + n_v;
    tracks_.push_back(track);
  }
  if (tracks_.size() > spec_.max_tracks) {
    // Keep the nearest (ties: mission order), then back to mission order. std::sort does not
    // allocate; the pairs (distance, index) are all distinct, so the order is total.
    std::sort(in_range_.begin(), in_range_.end());
    in_range_.resize(spec_.max_tracks);
    std::sort(in_range_.begin(), in_range_.end(),
              [](const auto& a, const auto& b) { return a.second < b.second; });
    // In place: the kept indices ascend and the k-th is ≥ k, so its slot is not yet overwritten.
    for (std::size_t k = 0; k < in_range_.size(); ++k) tracks_[k] = tracks_[in_range_[k].second];
    tracks_.resize(spec_.max_tracks);
  }
  return tracks_;
}

}  // namespace fleet::sim
