# expect: 14:5: phases[0].until: a condition is a mapping with exactly one of: error_below, altitude_below, time_in_phase, all, any
name: bad_condition
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
hierarchy: [position]
actions: {go: [position]}
phases:
  - name: go
    action: go
    until: {error_above: {task: position, value: 1}}
