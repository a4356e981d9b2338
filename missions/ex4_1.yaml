# yaml-language-server: $schema=../schemas/mission.schema.json
# Exercise 4.1 - fixed-base manipulation (ROBUST).
# Phases 1 and 2 are exercise 3.1 (navigate, land aligned to the rock). Phase 3 brings the tool to
# the rock (goal frame rock_goal: tool z pointing down) with the vehicle null-velocity task on top,
# so the landed vehicle acts as a fixed base and only the arm moves.
# Shows: the tool reaches the rock and the vehicle does not move during manipulation. The rock is at
# the edge of the arm's reach from the landing point (report 3.1 Q4): the position is reached with
# the arm almost stretched and the orientation, one level lower, keeps a residual of about 0.3 rad.
name: ex4_1
description: "fixed-base manipulation: land, then tool to the rock (exercise 4.1)"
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
    until: {altitude_below: 0.15}
  - name: manipulate
    action: manipulate
    until:
      error_below: {task: tool_position, value: 0.01}
transition_time: 2.0
