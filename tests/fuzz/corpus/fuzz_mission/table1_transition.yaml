# The transition of the article's illustrative example (Table I): three UAVs from the holding
# area to the start of the road search, temporal deconfliction, shortest total path length.
# No mission.plan: fleet_planner solves it (Eq. 6).
mission:
  name: table1_transition
  deconfliction: temporal
  separation: {planning: 2.0, required: 1.0}   # E_d, E [m]
  cost: length
vehicles:
  - id: 1
    start: {position: [0, 2.5, 1], speed: 0}              # course absent: the planner chooses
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
simulation:
  mode: lockstep
  seed: 1
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.02                        # sensor delay [s]: 2 control ticks
