# yaml-language-server: $schema=../../schemas/mission.schema.json
# Exercise 3.1 Q4 - after the aligned landing, a third phase with only the tool tasks.
# Phases 1 and 2 are ex3.yaml; phase 3 runs tool position and orientation alone.
# Shows: nothing holds the vehicle: it takes part in the tool motion and tilts (roll and pitch grow
# beyond the 0.1 rad the horizontal attitude allowed).
name: ex3_tool_only
description: "3.1 Q4: third phase with only the tool tasks"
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
  manipulate: [tool_position, tool_orientation]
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
