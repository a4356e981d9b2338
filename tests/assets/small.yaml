# A small two-phase mission used by the tests: go to a waypoint, then hold for two seconds.
name: small
robot: robust
environment: robust_site
simulation: {dt: 0.01, duration: 30, log_every: 5}
initial_state:
  pose: [10.5, 35.5, -37, 0, 0, 0]
tasks:
  horizontal: {type: horizontal_attitude}
  position: {type: vehicle_position, target: [10.5, 36.5, -37.5], gain: 0.8, max_speed: 0.5}
  orientation: {type: vehicle_orientation, target: [0, 0, 0.3], gain: 0.8}
  hold: {type: vehicle_null_velocity}
hierarchy:
  - horizontal
  - hold
  - [position, orientation]
actions:
  go: [horizontal, position, orientation]
  stop: [horizontal, hold]
phases:
  - name: go
    action: go
    until:
      all:
        - error_below: {task: position, value: 0.02}
        - error_below: {task: orientation, value: 0.02}
  - name: stop
    action: stop
    until: {time_in_phase: 2.0}
transition_time: 1.0
