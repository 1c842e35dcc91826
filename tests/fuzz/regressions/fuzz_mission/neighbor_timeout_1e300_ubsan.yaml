# Three vehicles fly a given (hand-made) plan of curved quintic Bézier paths, with sensor noise.
# The default mission of scripts/run_mission.sh until the planner solves missions itself.
mission:
  name: given_plan_three
  deconfliction: temporal
  separation: {planning: 2.0, required: 1.0}
vehicles:
  - id: 1
    start: {position: [0, 0, 2], speed: 0, course: 0}
    goal:  {position: [30, 22, 6], speed: 2, course: 0}
  - id: 2
    start: {position: [0, 6, 2], speed: 0, course: 0}
    goal:  {position: [30, 28, 6], speed: 2, course: 0}
  - id: 3
    start: {position: [0, 12, 2], speed: 0, course: 0}
    goal:  {position: [30, 34, 6], speed: 2, course: 0}
simulation:
  mode: lockstep
  dt_ctrl: 0.01
  dt_phys: 0.001
  seed: 7
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.0
network: {neighbor_timeout: 1e300}
