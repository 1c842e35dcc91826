# Time coordination over a switching network that is disconnected at every instant: the graph
# alternates between the single links 1-2 and 2-3, 0.5 s each; their union 1-2-3 is connected
# (the PE-like condition of Eq. 23). neighbor_timeout 5 ms is below one control period: a
# neighbour counts only at the tick its message is usable, so no stale (extrapolated) neighbour
# bridges a switch and the graph the vehicles use is disconnected at every tick too. Vehicle 3
# sets off 1.5 s late; the control run has coordination off.
mission:
  name: coord_switching
  plan: ../../../config/plans/given_plan_three.json
vehicles:
  - {id: 1, start: {position: [0, 0, 2]}, goal: {position: [30, 22, 6], speed: 2}}
  - {id: 2, start: {position: [0, 6, 2]}, goal: {position: [30, 28, 6], speed: 2}}
  - {id: 3, start: {position: [0, 12, 2]}, goal: {position: [30, 34, 6], speed: 2}, start_delay: 1.5}
simulation:
  seed: 21
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.02
network:
  topology: {edges: [[1, 2]]}
  schedule:
    - {at: 0.0, topology: {edges: [[1, 2]]}}
    - {at: 0.5, topology: {edges: [[2, 3]]}}
  switch_period: 1.0
  neighbor_timeout: 0.005
  seed: 9
