# Time coordination with 50 % loss on every link and 2 ticks of delay, against its control
# (coordination off): vehicle 3 sets off 1.5 s late, so only coordination brings the fleet
# together again.
mission:
  name: coord_loss_delay
  plan: ../../../config/plans/given_plan_three.json
vehicles:
  - {id: 1, start: {position: [0, 0, 2]}, goal: {position: [30, 22, 6], speed: 2}}
  - {id: 2, start: {position: [0, 6, 2]}, goal: {position: [30, 28, 6], speed: 2}}
  - {id: 3, start: {position: [0, 12, 2]}, goal: {position: [30, 34, 6], speed: 2}, start_delay: 1.5}
simulation:
  seed: 21
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.02
network: {topology: all_to_all, loss: 0.5, delay_ticks: 2, seed: 5}
