# yaml-language-server: $schema=../schemas/mission.schema.json
# Exercise 3.1 - navigation, then landing aligned to the rock (ROBUST).
# Phase 1 flies from [8.5, 38.5, -36] to the waypoint [10.5, 37.5, -38] keeping a minimum altitude
# and the vehicle horizontal. Phase 2 lands (altitude -> 0.1 m) while the alignment task turns the
# vehicle x axis towards the rock (horizontal projection). Shows: the vehicle touches down facing
# the rock; with a small alignment gain (--set tasks.alignment.gain=0.05) it touches down first.
name: ex3
description: navigation, then landing aligned to the rock (exercise 3.1)
robot: robust
environment: robust_site
simulation:
  dt: 0.005
  duration: 60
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
  alignment:
    type: alignment
    target: rock
    dofs: rotation
    kind: equality
    gain: 0.5
    max_speed: 0.3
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
  - alignment
  - landing
  - [position, orientation]
actions:
  navigate: [min_altitude, horizontal, position, orientation]
  land: [horizontal, alignment, landing]
phases:
  - name: navigate
    action: navigate
    until:
      all:
        - error_below: {task: position, value: 0.1}
        - error_below: {task: orientation, value: 0.1}
  - name: land
    action: land
    until: {altitude_below: 0.15}
transition_time: 2.0
