# Faults injected while flying (scripts/inject_fault.sh, see mission_case.py): the given curved plan,
# vehicle 3 sets off 1.5 s late (only coordination brings it back in step); a long run so the
# commands land mid-mission.
mission:
  name: inject_faults
  plan: ../../../config/plans/given_plan_three.json
vehicles:
  - {id: 1, start: {position: [0, 0, 2]}, goal: {position: [30, 22, 6], speed: 2}}
  - {id: 2, start: {position: [0, 6, 2]}, goal: {position: [30, 28, 6], speed: 2}}
  - {id: 3, start: {position: [0, 12, 2]}, goal: {position: [30, 34, 6], speed: 2}, start_delay: 1.5}
simulation:
  seed: 21
  duration: 80
  max_real_time_factor: 4   # the fault tools join the run while it flies (80 s in about 20 s of wall time)
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
