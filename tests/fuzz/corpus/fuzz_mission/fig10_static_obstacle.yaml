# The article's Fig. 10: a static obstacle on UAV 3's path during the sweep. Speed adjustment
# cannot separate a vehicle from a static obstacle, so UAV 3 replans a Bézier detour (Eq. 31)
# that keeps it d_safe from the obstacle's surface and rejoins its trajectory on schedule; UAV 1
# and UAV 2 do not replan. The detour may deviate Δp = 1.8 m: the plan keeps E_d = E + Δp.
# Control run: the same file with `avoidance: {enabled: false}` flies UAV 3 into the obstacle.
mission:
  name: fig10_static_obstacle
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
  - {id: 1, radius: 0.5, position: [40, 65.8, 10]}     # on UAV 3's lane, a little on the fleet's side
avoidance:
  detection_range: 25.0
  d_safe: 1.0
  t_sep: 2.0
  max_deviation: {position: 1.8, velocity: 3.0, acceleration: 3.0}
simulation:
  mode: lockstep
  seed: 1
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.02
