# Time coordination (issue 4), perfect network, on the given curved plan: vehicle 3 spawns 4 m
# behind its path start, so its virtual target waits and, through consensus, everybody's (Fig. 5).
mission:
  name: coord_offset
  plan: ../../../config/plans/given_plan_three.json
vehicles:
  - {id: 1, start: {position: [0, 0, 2]}, goal: {position: [30, 22, 6], speed: 2}}
  - {id: 2, start: {position: [0, 6, 2]}, goal: {position: [30, 28, 6], speed: 2}}
  - {id: 3, start: {position: [0, 12, 2]}, goal: {position: [30, 34, 6], speed: 2}, initial_position: [-4, 12, 2]}
simulation:
  seed: 21
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
