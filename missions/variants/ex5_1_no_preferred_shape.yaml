# yaml-language-server: $schema=../../schemas/mission.schema.json
# Exercise 5.1 Q3 - floating manipulation without the arm preferred shape (DexROV).
# As ex5_1.yaml with the preferred-shape task left out of the action.
# Shows: the tool still reaches the goal, but the arm changes its configuration and stretches
# towards the goal: joints 1-4 end clearly further from the preferred shape.
name: ex5_1_no_preferred_shape
description: "5.1 Q3: floating manipulation without the preferred shape"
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
  - tool_position
  - tool_orientation
  - preferred_shape
  - hold
actions:
  manipulate: [joint_limits, manipulability, horizontal, tool_position, tool_orientation]
phases:
  - name: manipulate
    action: manipulate
    until:
      all:
        - error_below: {task: tool_position, value: 0.005}
        - error_below: {task: tool_orientation, value: 0.01}
transition_time: 2.0
