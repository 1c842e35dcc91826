# The article's Fig. 9: a moving obstacle on a collision course with UAV 2 during the sweep. It
# descends through UAV 2's lane about 1.2 s after UAV 2 would get there: too close (Δt_v < t_sep,
# Eq. 28). Speed adjustment is feasible and preferable (Eq. 29), so UAV 2 asks the fleet to speed
# up (Eq. 30): its request is relayed over the coordination links, every vehicle adopts the same
# γ̇_d > 1, and the fleet passes t_sep ahead of the obstacle still coordinated and still
# separated from each other. Control run: `avoidance: {enabled: false}`.
mission:
  name: fig9_moving_obstacle
  deconfliction: temporal
  separation: {planning: 2.8, required: 1.0}
  cost: length
vehicles:
  - id: 1
    start: {position: [0, 60, 10], speed: 0, course: 0}
    goal:  {position: [16, 60, 10], speed: 4, course: 0, flight_path: 0}
    limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}
    route: [[56, 60, 10]]
  - id: 2
    start: {position: [0, 63, 10], speed: 0, course: 0}
    goal:  {position: [16, 63, 10], speed: 4, course: 0, flight_path: 0}
    limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}
    route: [[56, 63, 10]]
  - id: 3
    start: {position: [0, 66, 10], speed: 0, course: 0}
    goal:  {position: [16, 66, 10], speed: 4, course: 0, flight_path: 0}
    limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}
    route: [[56, 66, 10]]
network: {topology: all_to_all, loss: 0.0, delay_ticks: 0, seed: 1}
obstacles:
  - {id: 1, radius: 0.5, position: [36, 63, 17.5], velocity: [0, 0, -1.0], appear_at: 5.0}
  # Never a threat, so nothing may react to them: one crosses UAV 1's lane seconds after UAV 1
  # has passed (Δt_v ≥ t_sep), one stays far out of detection range.
  - {id: 2, radius: 0.5, position: [26, 60, 22], velocity: [0, 0, -1.0], appear_at: 5.0}
  - {id: 3, radius: 1.0, position: [30, 110, 10]}
avoidance:
  detection_range: 35.0
  d_safe: 1.0
  t_sep: 2.0
  max_deviation: {position: 1.8, velocity: 2.0, acceleration: 2.0}
simulation:
  mode: lockstep
  seed: 1
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.02
