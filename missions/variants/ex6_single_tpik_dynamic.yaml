# yaml-language-server: $schema=../../schemas/mission.schema.json
# Exercise 6.1 on a real vehicle - the single-TPIK scheme with the dynamic plant (work-class ROV).
# The mission of ex6_single_tpik.yaml with plant: dynamic (RexROV profile, as ex6_dynamic.yaml).
# Shows: the arm is solved with the commanded vehicle velocity, not the actual one; the tool error
# stays larger than with the parallel scheme of ex6_dynamic.yaml.
name: ex6_single_tpik_dynamic
description: "6.1 on the dynamic plant: single TPIK, RexROV dynamics under the current"
robot: dexrov
environment: dexrov_site
simulation:
  dt: 0.005
  duration: 50
  log_every: 10
initial_state:
  pose: [-1.9379, 4.3813, -29.8242, 0, 0, 0]
coordination: single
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
transition_time: 2.0
disturbances:
  - type: sinusoidal
    amplitude: [0.5, 0.5, 0, 0, 0, 0]
    frequency: 0.5       # [Hz]
    frame: world
plant:                 # the dynamic plant; a mapping, so that --set plant.sub_steps=2 and the like apply
  profile: rexrov            # the robot's own (dynamics: rexrov)
