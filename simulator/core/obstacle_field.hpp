#pragma once
/// The simulated world's obstacles (mission `obstacles:`): their true states over time, and
/// what a vehicle's obstacle sensor reports of them (`avoidance.detection_range`,
/// `avoidance.track_noise`). Plain C++, no DDS; time is passed in.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "config/parameters/parameter.hpp"

namespace fleet::sim {

/// One obstacle as the mission file gives it (the edge copies mission::ObstacleSpec in).
struct ObstacleSpec {
  std::uint16_t id = 0;                                ///< ≥ 1, unique (0 means "none" on the wire)
  double radius = 0.0;                                 ///< [m], > 0
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< where it is at appear_at, world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< constant, world [m/s]
  double appear_at = 0.0;                              ///< [s], ≥ 0: it exists from then on
};

/// An obstacle's true state at one time.
struct ObstacleState {
  std::uint16_t id = 0;
  double radius = 0.0;                             ///< [m]
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   ///< centre, world [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   ///< world [m/s]
  bool present = false;                            ///< t ≥ appear_at
};

/// A sensed obstacle: truth plus seeded noise, taken at time t.
struct ObstacleTrack {
  std::uint16_t id = 0;
  double t = 0.0;                                  ///< simulation time of the measurement [s]
  double radius = 0.0;                             ///< [m], the true radius (not noised)
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   ///< centre, world [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   ///< world [m/s]
};

/// The obstacles of a mission. An obstacle exists from appear_at on and moves at constant
/// velocity: p_o(t) = position + velocity (t − appear_at) for t ≥ appear_at; before that it
/// is absent (present = false, p_W = position, v_W = 0).
class ObstacleField {
 public:
  /// Throws std::invalid_argument naming `obstacles[i].<key>` for an id of 0 or a repeated id,
  /// a radius that is not finite and > 0, a non-finite position or velocity, or an appear_at
  /// that is not finite and ≥ 0 (start-up).
  explicit ObstacleField(std::vector<ObstacleSpec> obstacles);

  std::size_t size() const { return obstacles_.size(); }
  bool empty() const { return obstacles_.empty(); }
  const std::vector<ObstacleSpec>& obstacles() const { return obstacles_; }

  /// The true state of obstacle `index` (mission order) at simulation time t [s].
  ObstacleState StateAt(std::size_t index, double t) const;

  /// The true states of the obstacles present at t, in mission order, into `out` (cleared
  /// first; no allocation once its capacity is size()).
  void PresentAt(double t, std::vector<ObstacleState>* out) const;

 private:
  std::vector<ObstacleSpec> obstacles_;
};

/// Parameters of a vehicle's obstacle sensor.
/// The largest sensor range a mission may give [m] (what the vehicles' validators accept of a
/// track's distance, idl/transport/validate.cpp).
inline constexpr double kMaxDetectionRange = 1e5;

/// The noise of a sensed obstacle (mission `avoidance.track_noise`).
struct TrackNoise {
  double position = 0.05;  ///< σ of each position component [m]
  double velocity = 0.05;  ///< σ of each velocity component [m/s]

  template <class Self, class Visitor>
  static void Parameters(Self& self, Visitor& visit) {
    visit.Number("position", self.position, params::kNonNegative);
    visit.Number("velocity", self.velocity, params::kNonNegative);
  }
  std::optional<params::Violation> Relations() const { return std::nullopt; }
};

/// A vehicle's obstacle sensor: the mission's `avoidance.detection_range` and
/// `avoidance.track_noise` (the vehicle is told the range, config/loader/vehicle_params.cpp).
struct ObstacleSensingSpec {
  double detection_range = 15.0;  ///< d_s [m] (Eq. 27)
  TrackNoise track_noise;
  std::size_t max_tracks = 16;    ///< at most this many tracks per tick (the IDL bound), ≥ 1

  template <class Self, class Visitor>
  static void Parameters(Self& self, Visitor& visit) {
    visit.Number("detection_range", self.detection_range, params::Bound{0.0, true, kMaxDetectionRange, false});
    visit.Section("track_noise", self.track_noise);
  }
  std::optional<params::Violation> Relations() const { return std::nullopt; }
};

/// One vehicle's obstacle sensor. At a tick at time t with the vehicle's TRUE position p_WB it
/// reports every obstacle present at t whose CENTRE is within the detection range,
///   |p_WB − p_o(t)| ≤ d_s                                                    (Eq. 27),
/// as a track p̂ = p_o + n_p, v̂ = v_o + n_v with n_p, n_v ~ N(0, σ²) per component, radius
/// exact. (Eq. 27 gates on the centre distance; the clearance to the surface is that minus
/// the radius.) More than max_tracks in range: the max_tracks nearest (ties: mission order).
/// Tracks come in mission order.
///
/// Randomness: one std::mt19937_64 per vehicle, seeded from (seed, vehicle_id) by
/// ObstacleStreamSeed — not the stream of the vehicle's state sensor (SensorModel). Every
/// Sense call draws the same 6 normals (position x, y, z, then velocity x, y, z) for EVERY
/// obstacle of the field in mission order, present, in range or not, also for σ = 0: the noise
/// of obstacle o at the n-th call depends on (seed, vehicle, n, o) only, not on where the
/// vehicle flew, so a run with and without avoidance sees the same noise on the same tick.
class ObstacleSensor {
 public:
  /// Throws std::invalid_argument if detection_range is not finite and > 0, a σ is negative or
  /// not finite, or max_tracks is 0. Buffers for `field_size` obstacles are reserved here.
  ObstacleSensor(const ObstacleSensingSpec& spec, std::uint64_t seed, std::uint16_t vehicle_id,
                 std::size_t field_size);

  /// Call exactly once per control tick of a live vehicle. Never throws; allocates nothing
  /// while field.size() ≤ the field_size given at construction. The reference stays valid
  /// until the next call.
  const std::vector<ObstacleTrack>& Sense(const ObstacleField& field, const Eigen::Vector3d& p_WB, double t);

  const ObstacleSensingSpec& spec() const { return spec_; }
  /// The seed this sensor's generator was started with (for logs).
  std::uint64_t stream_seed() const { return stream_seed_; }

 private:
  ObstacleSensingSpec spec_;
  std::uint64_t stream_seed_;
  std::mt19937_64 generator_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::vector<std::pair<double, std::size_t>> in_range_;  ///< (centre distance, index in tracks_)
  std::vector<ObstacleTrack> tracks_;                     ///< what Sense returns
};

/// The obstacle sensor's stream seed: (seed, vehicle_id) mixed like VehicleStreamSeed, then
/// salted so that it differs from the state sensor's stream of the same vehicle.
std::uint64_t ObstacleStreamSeed(std::uint64_t seed, std::uint16_t vehicle_id);

}  // namespace fleet::sim
