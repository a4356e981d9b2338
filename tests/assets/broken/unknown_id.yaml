# expect: 11:5: hierarchy[1]: unknown task 'orientation'; valid choices: position
name: unknown_id
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
hierarchy:
  - position
  - orientation
