# The article's road search (its motivating example and Figs. 7–10), the default mission of
# scripts/demo.sh. Three UAVs hover at their Table I start points, fly the planned transition,
# arrive together at 4 m/s where their sweep lanes begin, then sweep the road side by side,
# coordinated so that their cameras' footprints overlap. During the sweep a moving obstacle
# comes down on UAV 2's lane (avoided by a fleet-wide speed adjustment, Fig. 9) and a static
# obstacle stands on UAV 3's lane (avoided by replanning a detour, Fig. 10). Noise, sensor delay,
# 10 % coordination loss, the 6DOF models. scripts/demo.sh tasks two vehicles while it flies
# (scripts/task.sh, docs/tasks.md): UAV 1 inspects a new point of interest off the road's right
# edge and UAV 3 sweeps a secondary road branching off to the left, each planned onboard and
# rejoining its lane in time with the fleet (the article's Fig. 2). A point known before take-off
# goes in the file instead (points_of_interest:, planned on the ground: road_search_l5.yaml).
mission:
  name: road_search
  deconfliction: temporal
  separation: {planning: 2.8, required: 1.0}   # E_d ≥ E + Δp: a detour keeps E from the others
  cost: length
vehicles:                # file order = lanes from right to left, looking along the road
  - id: 1
    start: {position: [0, 2.5, 1], speed: 0}
    limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}
  - id: 2
    start: {position: [5, 5, 1], speed: 0}
    limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}
  - id: 3
    start: {position: [3, 1, 1], speed: 0}
    limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}
road:
  # Point A of the article at (45, 63): the lanes begin at Table I's goals (45, 60..66, 10).
  centreline: [[45, 63], [185, 63]]
  altitude: 10
  speed: 4
  lateral_spacing: 3
  footprint_width: 6     # a nadir camera's ground footprint across the track at 10 m [m]
  width: 10
obstacles:
  # Comes down onto UAV 2's lane where UAV 2 will be ~10 s into the sweep: the fleet slows.
  - {id: 1, radius: 0.5, position: [85, 63, 18.3], velocity: [0, 0, -1.0], appear_at: 27.3}
  # Stands on UAV 3's lane, a little on the fleet's side: UAV 3 replans a detour.
  - {id: 2, radius: 0.5, position: [150, 65.8, 10]}
network: {topology: all_to_all, loss: 0.1, delay_ticks: 0, seed: 1}
avoidance:
  detection_range: 30.0
  d_safe: 1.0
  t_sep: 2.0
  max_deviation: {position: 1.8, velocity: 2.0, acceleration: 2.0}
simulation:
  mode: lockstep
  # At most 10x real time (about 7 s of wall time), so that the ground station's tasks reach the
  # vehicles before the ticks they are planned at.
  max_real_time_factor: 10
  seed: 1
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.02
