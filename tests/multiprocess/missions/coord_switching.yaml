# Time coordination over a switching network in which every single graph is disconnected but
# their union is connected; vehicle 3 spawns 4 m behind its path start (Fig. 5).
mission:
  name: coord_switching
  plan: ../../../config/plans/given_plan_three.json
vehicles:
  - {id: 1, start: {position: [0, 0, 2]}, goal: {position: [30, 22, 6], speed: 2}}
  - {id: 2, start: {position: [0, 6, 2]}, goal: {position: [30, 28, 6], speed: 2}}
  - {id: 3, start: {position: [0, 12, 2]}, goal: {position: [30, 34, 6], speed: 2}, initial_position: [-4, 12, 2]}
simulation:
  seed: 21
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
# Every single graph is disconnected (one edge each); their union 1-2-3 is connected.
network:
  topology: {edges: [[1, 2]]}
  schedule:
    - {at: 0.0, topology: {edges: [[1, 2]]}}
    - {at: 0.5, topology: {edges: [[2, 3]]}}
  switch_period: 1.0
  seed: 9
