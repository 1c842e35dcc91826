# The article's Fig. 5: the Table I transition with UAV 3 spawned 6 m from the start of its path.
# Its virtual target slows, and through consensus (Eq. 24) everybody's; all arrive together,
# late against the plan (the article: about 0.4 s). For Fig. 5d fly it again with network.topology: line.
mission:
  name: fig5_coordination
  deconfliction: temporal
  separation: {planning: 2.0, required: 1.0}
  cost: length
vehicles:
  - id: 1
    start: {position: [0, 2.5, 1], speed: 0}
    goal:  {position: [45, 60, 10], speed: 4, course: 0, flight_path: 0}
    limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}
  - id: 2
    start: {position: [5, 5, 1], speed: 0}
    goal:  {position: [45, 63, 10], speed: 4, course: 0, flight_path: 0}
    limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}
  - id: 3
    start: {position: [3, 1, 1], speed: 0}
    goal:  {position: [45, 66, 10], speed: 4, course: 0, flight_path: 0}
    limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}
    initial_position: [3, -5, 1]     # 6 m from its path's start
network: {topology: all_to_all, loss: 0.0, delay_ticks: 0, seed: 1}
simulation:
  mode: lockstep
  seed: 1
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.02                        # sensor delay [s]: 2 control ticks
