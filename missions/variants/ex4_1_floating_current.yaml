# yaml-language-server: $schema=../../schemas/mission.schema.json
# Exercise 4.1 Q3 - manipulation with the null-velocity task while floating in a current.
# As ex4_1.yaml, but phase 2 descends only to 0.8 m (altitude target 0.8) and phase 3 has no altitude
# task, so the vehicle floats; a sinusoidal current (0.1 m/s on world x and y, 0.1 Hz) acts all along.
# Shows: the null-velocity task keeps the commanded vehicle velocity at exactly zero, yet the vehicle
# drifts about 0.3 m with the current; from 0.8 m up the arm stretches out and the tool does not reach
# the rock (the mission runs to its duration).
name: ex4_1_floating_current
description: "4.1 Q3: floating manipulation under a current"
robot: robust
environment: robust_site
simulation:
  dt: 0.005
  duration: 50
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
    target: 0.8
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
  hold:
    type: vehicle_null_velocity
  tool_position:
    type: tool_position
    goal: rock_goal
    gain: 0.5
    max_speed: 0.3
  tool_orientation:
    type: tool_orientation
    goal: rock_goal
    gain: 0.5
    max_speed: 0.3
hierarchy:
  - hold
  - min_altitude
  - horizontal
  - alignment
  - landing
  - [position, orientation]
  - tool_position
  - tool_orientation
actions:
  navigate: [min_altitude, horizontal, position, orientation]
  land: [horizontal, alignment, landing]
  manipulate: [hold, tool_position, tool_orientation]
phases:
  - name: navigate
    action: navigate
    until:
      all:
        - error_below: {task: position, value: 0.1}
        - error_below: {task: orientation, value: 0.1}
  - name: land
    action: land
    until: {altitude_below: 0.85}
  - name: manipulate
    action: manipulate
    until:
      error_below: {task: tool_position, value: 0.01}
transition_time: 2.0
disturbances:
  - type: sinusoidal
    amplitude: [0.1, 0.1, 0, 0, 0, 0]
    frequency: 0.1
    frame: world
