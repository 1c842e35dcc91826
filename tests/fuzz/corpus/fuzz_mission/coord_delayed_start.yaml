# Time coordination against its control (coordination off): vehicle 3 sets off 2 s after the
# mission start (a late take-off clearance). Coordinated, the others slow down and vehicle 3
# speeds up until all virtual times agree, and the three arrive together; uncoordinated,
# vehicle 3 flies its plan 2 s behind the others all the way and arrives 2 s late.
mission:
  name: coord_delayed_start
  plan: ../../../config/plans/given_plan_three.json
vehicles:
  - {id: 1, start: {position: [0, 0, 2]}, goal: {position: [30, 22, 6], speed: 2}}
  - {id: 2, start: {position: [0, 6, 2]}, goal: {position: [30, 28, 6], speed: 2}}
  - {id: 3, start: {position: [0, 12, 2]}, goal: {position: [30, 34, 6], speed: 2}, start_delay: 2.0}
simulation:
  seed: 21
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.02
