# yaml-language-server: $schema=../schemas/mission.schema.json
# Exercise 1.1 - safe waypoint navigation (ROBUST).
# From [10.5, 35.5, -36, 0, 0, pi/2] to the waypoint [10.5, 37.5, -38] with zero attitude, keeping
# a minimum altitude and the vehicle horizontal. Shows: the target pose is reached; the
# horizontal-attitude inequality stays inactive because the motion never tilts the vehicle.
name: ex1
description: safe waypoint navigation (exercise 1.1)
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
    target: [0, 0, 0]
    gain: 0.5
    max_speed: 0.3
hierarchy:
  - min_altitude
  - horizontal
  - [position, orientation]
actions:
  navigate: [min_altitude, horizontal, position, orientation]
phases:
  - name: navigate
    action: navigate
    until:
      all:
        - error_below: {task: position, value: 0.01}
        - error_below: {task: orientation, value: 0.01}
