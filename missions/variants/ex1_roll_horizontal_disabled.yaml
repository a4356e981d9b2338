# yaml-language-server: $schema=../../schemas/mission.schema.json
# Exercise 1.1 Q2 - target roll pi/2 with the horizontal attitude disabled.
# Same start and waypoint as ex1.yaml; the target orientation is [pi/2, 0, 0]; the navigate action
# leaves the horizontal-attitude task out (its activation is 0 throughout).
# Shows: nothing opposes the rotation; the roll reaches pi/2.
name: ex1_roll_horizontal_disabled
description: target roll pi/2, 1.1 Q2, horizontal attitude disabled
robot: robust
environment: robust_site
simulation:
  dt: 0.005
  duration: 30
  log_every: 10
initial_state:
  pose: [10.5, 35.5, -36, 0, 0, pi/2]
tasks:
  min_altitude:
    type: minimum_altitude
    minimum: 1.0
    buffer: 0.5
    gain: 0.5
  horizontal:
    type: horizontal_attitude
    maximum: 0.1
    buffer: 0.075
    gain: 0.2
  position:
    type: vehicle_position
    target: [10.5, 37.5, -38]
    gain: 0.5
    max_speed: 0.5
  orientation:
    type: vehicle_orientation
    target: [pi/2, 0, 0]
    gain: 0.5
    max_speed: 0.3
hierarchy:
  - min_altitude
  - horizontal
  - [position, orientation]
actions:
  navigate: [min_altitude, position, orientation]
phases:
  - name: navigate
    action: navigate
    until:
      all:
        - error_below: {task: position, value: 0.02}
        - error_below: {task: orientation, value: 0.02}
