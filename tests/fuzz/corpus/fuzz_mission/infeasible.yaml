# Two goals 1 m apart while the planning separation E_d is 2 m: no plan can meet it.
mission:
  name: infeasible
  separation: {planning: 2.0, required: 1.0}
vehicles:
  - {id: 1, start: {position: [0, 0, 2]}, goal: {position: [30, 10, 5], speed: 2, course: 0}}
  - {id: 2, start: {position: [0, 8, 2]}, goal: {position: [30, 11, 5], speed: 2, course: 0}}
simulation: {startup_timeout: 60}
