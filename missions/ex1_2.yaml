# yaml-language-server: $schema=../schemas/mission.schema.json
# Exercise 1.2 - safe waypoint navigation with a minimum altitude (ROBUST).
# From [48.5, 11.5, -33, 0, 0, -pi/2] to [50, -12.5, -33] over the seamount ridge of robust_site,
# whose top leaves 0.8..2 m of altitude at z = -33. The minimum altitude is the top priority.
# Shows: with h_min = 1 the vehicle climbs over the bump, never drops meaningfully below 1 m and
# reaches the target; with --set tasks.min_altitude.minimum=5 (or 10) the minimum altitude stays
# active, the vehicle holds h_min and the target depth is never reached.
name: ex1_2
description: waypoint navigation with a minimum altitude (exercise 1.2)
robot: robust
environment: robust_site
simulation:
  dt: 0.005
  duration: 80
  log_every: 10
initial_state:
  pose: [48.5, 11.5, -33, 0, 0, -pi/2]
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
    target: [50, -12.5, -33]
    gain: 0.5
    max_speed: 0.5
  orientation:
    type: vehicle_orientation
    target: [0, 0, -pi/2]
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
        - error_below: {task: position, value: 0.05}
        - error_below: {task: orientation, value: 0.05}
