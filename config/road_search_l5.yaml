# A road the article never flew: an L-shaped road with a 90° left turn, swept by five UAVs side
# by side. The outer lanes fly faster through the corner and the inner ones slower, so the
# fleet stays abreast and the footprints keep overlapping. Noise, sensor delay and 10 %
# coordination loss, as in the road search; a point of interest planned ahead for UAV 1.
mission:
  name: road_search_l5
  deconfliction: temporal
  separation: {planning: 2.0, required: 1.0}
  cost: length
vehicles:                # file order = lanes from right to left, looking along the road
  - {id: 1, start: {position: [0, 0, 1], speed: 0}, limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}}
  - {id: 2, start: {position: [4, 0, 1], speed: 0}, limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}}
  - {id: 3, start: {position: [8, 0, 1], speed: 0}, limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}}
  - {id: 4, start: {position: [2, 4, 1], speed: 0}, limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}}
  - {id: 5, start: {position: [6, 4, 1], speed: 0}, limits: {v_d_max: 6.76, a_d_max: 4.28, v_max: 10, a_max: 12}}
road:
  centreline: [[40, 40], [100, 40], [100, 100]]
  altitude: 10
  speed: 4
  lateral_spacing: 3
  footprint_width: 6
  width: 16
points_of_interest:
  # Known before take-off, so planned on the ground: UAV 1 leaves its lane to pass over a point
  # 6 m off the road's right edge and rejoins its lane in time with the fleet.
  - {id: 1, vehicle: 1, position: [70, 28, 8], radius: 0.5}
network: {topology: all_to_all, loss: 0.1, delay_ticks: 0, seed: 1}
simulation:
  mode: lockstep
  seed: 1
  noise: {position: 0.02, velocity: 0.05, attitude_deg: 0.5, rate: 0.01}
  delay: 0.02
