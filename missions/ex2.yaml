# yaml-language-server: $schema=../schemas/mission.schema.json
# Exercise 2.2 - mission phases: safe waypoint navigation, then landing (ROBUST).
# Phase 1 flies from [8.5, 38.5, -36, 0, -0.06, 0.5] to the waypoint [10.5, 37.5, -38] (same
# attitude) under the minimum altitude and horizontal attitude; when the pose errors are below
# 0.05 the landing action takes over: the pose tasks fade out and the altitude task fades in over
# transition_time (no discontinuity in the activations, unlike a hard phase switch).
# Shows: the switch happens at the waypoint, every activation is continuous, the vehicle lands.
name: ex2
description: waypoint navigation, then landing (exercise 2.2)
robot: robust
environment: robust_site
simulation:
  dt: 0.005
  duration: 40
  log_every: 10
initial_state:
  pose: [8.5, 38.5, -36, 0, -0.06, 0.5]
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
  landing:
    type: altitude
    target: 0.1
    gain: 0.5
    max_speed: 0.3
  position:
    type: vehicle_position
    target: [10.5, 37.5, -38]
    gain: 0.5
    max_speed: 0.5
  orientation:
    type: vehicle_orientation
    target: [0, -0.06, 0.5]
    gain: 0.5
    max_speed: 0.3
hierarchy:
  - min_altitude
  - horizontal
  - landing
  - [position, orientation]
actions:
  navigate: [min_altitude, horizontal, position, orientation]
  land: [horizontal, landing]
phases:
  - name: navigate
    action: navigate
    until:
      all:
        - error_below: {task: position, value: 0.05}
        - error_below: {task: orientation, value: 0.05}
  - name: land
    action: land
    until: {altitude_below: 0.12}
transition_time: 2.0
