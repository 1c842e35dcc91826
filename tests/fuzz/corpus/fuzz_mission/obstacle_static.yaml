# Obstacles in the world (issue 9): the given curved plan of three vehicles with a static
# obstacle right on vehicle 3's path at its midpoint (ζ = 0.5: [15, 21.4375, 4]), and a moving
# one that appears at 5 s far from everybody. detection_range 5 m: only vehicle 3 senses the
# static one (as in the article's Fig. 10). A control run (avoidance off): vehicle 3 flies
# through it, so summary.json's min_obstacle_distance is about −0.5 m and obstacle_clearance_ok
# is false without failing the mission. Checks the files (obstacles.csv, events.csv
# "obstacles_sensed", summary.json), not the avoidance; not in ctest.
mission:
  name: obstacle_static
  plan: ../../../config/plans/given_plan_three.json
vehicles:
  - {id: 1, start: {position: [0, 0, 2]}, goal: {position: [30, 22, 6], speed: 2}}
  - {id: 2, start: {position: [0, 6, 2]}, goal: {position: [30, 28, 6], speed: 2}}
  - {id: 3, start: {position: [0, 12, 2]}, goal: {position: [30, 34, 6], speed: 2}}
obstacles:
  - {id: 1, radius: 0.5, position: [15, 21.4375, 4]}
  - {id: 2, radius: 1.0, position: [45, 0, 8], velocity: [-1, 0, 0], appear_at: 5.0}
avoidance:
  enabled: false
  detection_range: 5.0
  d_safe: 1.0
  track_noise: {position: 0.05, velocity: 0.05}
simulation:
  seed: 31
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
