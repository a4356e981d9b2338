# yaml-language-server: $schema=../schemas/mission.schema.json
# Exercise 4.2 - fixed-base manipulation within the joint limits (ROBUST).
# As ex4_1.yaml, with the arm joint limits (two-sided inequalities, 0.1 rad buffer) and the
# manipulability (lower bound 0.02, buffer 0.03) as safety tasks above everything in phase 3.
# Shows: the tool reaches the rock, the vehicle does not move, every joint stays inside its limits
# at every step (joint 6 starts close to its lower limit and its activation rises).
name: ex4
description: "fixed-base manipulation with joint limits and manipulability (exercise 4.2)"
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
  hold:
    type: vehicle_null_velocity
  joint_limits:
    type: joint_limits
    buffer: 0.1
    gain: 0.5
  manipulability:
    type: manipulability
    minimum: 0.02
    buffer: 0.03
    target: 0.12
    gain: 0.1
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
  - joint_limits
  - manipulability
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
  manipulate: [joint_limits, manipulability, hold, tool_position, tool_orientation]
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
  - name: manipulate
    action: manipulate
    until:
      error_below: {task: tool_position, value: 0.01}
transition_time: 2.0
