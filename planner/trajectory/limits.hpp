#pragma once
/// Dynamic limits of one vehicle, shared by planning and guidance.

namespace fleet::planner {

/// Planning limits (v_d_max, a_d_max) strictly below the physical ones (v_max, a_max), Eq. (8):
/// the planner keeps every trajectory within the first pair, the controllers may use the
/// headroom up to the second (Eqs. 17, 19).
struct Limits {
  double v_d_max = 6.76;  ///< [m/s]
  double a_d_max = 4.28;  ///< [m/s²]
  double v_max = 10.0;    ///< [m/s]
  double a_max = 12.0;    ///< [m/s²]
};

}  // namespace fleet::planner
