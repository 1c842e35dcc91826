# One vehicle flies a given curved quintic Bézier path from hover to hover, with sensor noise.
mission:
  name: given_plan_one
  plan: plans/given_plan_one.json
vehicles:
  - id: 1
    start: {position: [0, 0, 2], speed: 0, course: 0}
    goal:  {position: [30, 22, 6], speed: 0, course: 0}
simulation:
  mode: lockstep
  seed: 3
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
