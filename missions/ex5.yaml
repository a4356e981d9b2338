# yaml-language-server: $schema=../schemas/mission.schema.json
# Exercise 5.2 - waypoint navigation to just above the goal, then floating manipulation (DexROV).
# Phase 1 flies the vehicle to [-1.94, 10.66, -29.37] (1.5 m above the tool goal) with the arm
# still; phase 2 is the floating manipulation of ex5_1.yaml plus the vehicle null velocity at the
# lowest priority, so the vehicle keeps still when possible.
# Shows: the vehicle reaches the waypoint with the arm still, then the arm moves and the tool
# reaches the goal; the vehicle moves about 0.2 m, where joints 5-7 alone (1-4 held by the preferred
# shape above the null velocity) cannot place the tool.
name: ex5
description: "waypoint navigation, then floating manipulation (exercise 5.2)"
robot: dexrov
environment: dexrov_site
simulation:
  dt: 0.005
  duration: 40
  log_every: 10
initial_state:
  pose: [-1.9379, 4.3813, -29.8242, 0, 0, 0]
tasks:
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
  horizontal:
    type: horizontal_attitude
    maximum: 0.1
    buffer: 0.075
    gain: 0.2
  position:
    type: vehicle_position
    target: [-1.94, 10.66, -29.37]
    gain: 0.5
    max_speed: 0.5
  orientation:
    type: vehicle_orientation
    target: [0, 0, 0]
    gain: 0.5
    max_speed: 0.3
  tool_position:
    type: tool_position
    goal: pipe_goal
    gain: 0.5
    max_speed: 0.3
  tool_orientation:
    type: tool_orientation
    goal: pipe_goal
    gain: 0.5
    max_speed: 0.3
  preferred_shape:
    type: preferred_shape
    joints: [1, 2, 3, 4]
    shape: [-0.0031, 1.2586, 0.0128, -1.2460]
    gain: 0.5
  hold:
    type: vehicle_null_velocity
hierarchy:
  - joint_limits
  - manipulability
  - horizontal
  - [position, orientation]
  - tool_position
  - tool_orientation
  - preferred_shape
  - hold
actions:
  navigate: [horizontal, position, orientation]
  manipulate: [joint_limits, manipulability, horizontal, tool_position, tool_orientation, preferred_shape, hold]
phases:
  - name: navigate
    action: navigate
    until:
      all:
        - error_below: {task: position, value: 0.05}
        - error_below: {task: orientation, value: 0.05}
  - name: manipulate
    action: manipulate
    until:
      all:
        - error_below: {task: tool_position, value: 0.005}
        - error_below: {task: tool_orientation, value: 0.01}
transition_time: 2.0
