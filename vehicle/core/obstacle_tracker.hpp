#pragma once
/// Obstacle tracks → predicted obstacle trajectories ("Detection": "the obstacle's trajectory
/// can be predicted using measurements of current position and velocity ... updated at any
/// time according to newly available information").
///
/// Per obstacle a short least-squares fit smooths the noisy tracks: over the tracks of the last
/// `window` seconds (at most kMaxSamples), the line p(t) = p + v (t − t_last) minimising
///   Σ_i |p_i − p − v (t_i − t_last)|² + λ Σ_i |v_i − v|²      (λ = velocity_weight [s²]),
/// a 2 × 2 system shared by the three axes. Its noise depends on the window, not on the track
/// rate (an alpha-beta filter's β/dt term amplifies position noise at a 100 Hz tick); the first
/// track alone gives its own position and velocity.
/// The prediction is the constant-velocity line p_o(t) = p + v (t − t_track) as a degree-1
/// Bézier over [t_now, t_now + horizon].

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace fleet::vehicle {

/// One sensed track (noisy), world frame.
struct ObstacleTrack {
  std::uint16_t id = 0;
  double t = 0.0;                                  ///< time of the measurement [s]
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   ///< position [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   ///< velocity [m/s]
  double radius = 0.0;                             ///< [m], ≥ 0
};

/// The predicted obstacle: p_o(t) = curve.col(0) b¹_0(s) + curve.col(1) b¹_1(s),
/// s = (t − t0)/(t1 − t0) (extrapolate linearly outside: constant velocity).
struct ObstaclePrediction {
  std::uint16_t id = 0;
  double t0 = 0.0;  ///< [s]
  double t1 = 0.0;  ///< [s], > t0
  Eigen::Matrix<double, 3, 2> curve = Eigen::Matrix<double, 3, 2>::Zero();  ///< [m]
  double radius = 0.0;     ///< [m]
  bool is_static = false;  ///< filtered speed below the static threshold: curve is one point
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< filtered position at t0 [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< filtered velocity [m/s] (zero if static)

  /// The predicted centre at time t [m]: the point when static, else the line (extrapolated).
  Eigen::Vector3d At(double t) const;
};

class ObstacleTracker {
 public:
  static constexpr std::size_t kDefaultCapacity = 32;

  static constexpr std::size_t kMaxSamples = 128;  ///< tracks kept per obstacle

  /// static_speed [m/s]: below this filtered speed an obstacle is static. forget_after [s]:
  /// an obstacle without a track for longer is dropped by Forget. window [s] (> 0): tracks
  /// older than this before the newest are not fitted. velocity_weight [s²] (> 0): λ above.
  /// capacity: obstacles held without allocating.
  explicit ObstacleTracker(double static_speed = 0.1, double forget_after = 1.0, double window = 1.0,
                           double velocity_weight = 0.05, std::size_t capacity = kDefaultCapacity);

  /// Feeds one track. Ignored (returns false): non-finite values, negative radius, or a track
  /// not newer than the obstacle's last one. More than `capacity` obstacles allocate.
  bool Update(const ObstacleTrack& track);

  /// The constant-velocity prediction over [t_now, t_now + horizon] (horizon > 0), or nullopt
  /// for an unknown id.
  std::optional<ObstaclePrediction> Predict(std::uint16_t id, double t_now, double horizon) const;

  /// Drops the obstacles whose last track is older than t_now − forget_after.
  void Forget(double t_now);

  /// Ids of the obstacles held (order unspecified; valid until the next Update/Forget).
  const std::vector<std::uint16_t>& ids() const { return ids_; }
  std::size_t size() const { return ids_.size(); }

 private:
  struct Sample {
    double t = 0.0;
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  };
  struct Filter {
    double t = 0.0;                                 // time of the last track [s]
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // fitted at t
    Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
    double radius = 0.0;
    std::array<Sample, kMaxSamples> samples{};  // ring buffer, newest at head - 1
    std::size_t head = 0;
    std::size_t count = 0;
  };
  void Fit(Filter& filter) const;
  const Filter* Find(std::uint16_t id) const;
  Filter* Find(std::uint16_t id) {
    return const_cast<Filter*>(static_cast<const ObstacleTracker*>(this)->Find(id));
  }

  double static_speed_;
  double forget_after_;
  double window_;
  double velocity_weight_;
  std::vector<std::uint16_t> ids_;  // ids_[i] owns filters_[i]
  std::vector<Filter> filters_;
};

}  // namespace fleet::vehicle
