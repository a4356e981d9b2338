# yaml-language-server: $schema=../../schemas/mission.schema.json
# Exercise 3.1 on a small vehicle - navigation, then landing aligned to the rock, BlueROV2 Heavy dynamics.
# The mission of ex3.yaml flown by the bluerov2_heavy robot (the vehicle alone: the course's arm is
# far too big for a 13.5 kg vehicle, see docs/dynamics.md) on the dynamic plant: von Benzon et
# al.'s model, 8 thrusters of 30 N with a lag, a velocity controller. The landing stops 0.15 m
# above the floor: the hull's bottom is 0.127 m below the vehicle origin.
# Shows: the kinematic layer's references are tracked with a lag; the vehicle still touches down
# facing the rock.
name: ex3_bluerov2
description: "3.1 on the dynamic plant: a BlueROV2 Heavy lands aligned to the rock"
robot: bluerov2_heavy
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
    target: 0.15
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
    until: {altitude_below: 0.2}
transition_time: 2.0
plant:                 # the dynamic plant; a mapping, so that --set plant.sub_steps=2 and the like apply
  profile: bluerov2_heavy    # the robot's own
