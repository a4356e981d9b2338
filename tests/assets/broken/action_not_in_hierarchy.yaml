# expect: 13:18: actions.go[1]: task 'hold' is not in the hierarchy
name: action
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
  hold: {type: vehicle_null_velocity}
hierarchy:
  - position
actions:
  go: [position, hold]
phases:
  - {name: go, action: go}
