# yaml-language-server: $schema=../schemas/mission.schema.json
# Exercise 2.1 - a basic landing action (ROBUST).
# From [10.5, 37.5, -38, 0, -0.06, 0.5] (1.57 m above the plateau) the altitude equality task drives
# the measured altitude to 0.1 m (the sensor sits above the hull bottom) under the horizontal
# attitude. Shows: the altitude activation is 1 throughout (an equality objective) and the vehicle
# lands; the mission ends when the altitude is below 0.12 m.
name: ex2_1
description: landing with the altitude equality task (exercise 2.1)
robot: robust
environment: robust_site
simulation:
  dt: 0.005
  duration: 30
  log_every: 10
initial_state:
  pose: [10.5, 37.5, -38, 0, -0.06, 0.5]
tasks:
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
hierarchy:
  - horizontal
  - landing
phases:
  - name: land
    action: land
    until: {altitude_below: 0.12}
actions:
  land: [horizontal, landing]
