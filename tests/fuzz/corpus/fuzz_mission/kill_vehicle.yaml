# Three vehicles on the given curved plan; the test kills vehicle 2's process mid-mission.
# Vehicle 3 sets off 1.5 s late: the survivors arrive together only if they still coordinate.
# A long run and a short vehicle_timeout so the loss happens and is detected well before the end.
mission:
  name: kill_vehicle
  plan: ../../../config/plans/given_plan_three.json
vehicles:
  - {id: 1, start: {position: [0, 0, 2]}, goal: {position: [30, 22, 6], speed: 2}}
  - {id: 2, start: {position: [0, 6, 2]}, goal: {position: [30, 28, 6], speed: 2}}
  - {id: 3, start: {position: [0, 12, 2]}, goal: {position: [30, 34, 6], speed: 2}, start_delay: 1.5}
simulation:
  seed: 11
  duration: 40
  vehicle_timeout: 1.5
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
