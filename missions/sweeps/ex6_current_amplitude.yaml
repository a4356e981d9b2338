# yaml-language-server: $schema=../../schemas/sweep.schema.json
# Exercise 6.1 Q2 - amplitude of the sinusoidal current (world x and y, 0.5 Hz): 0.5, 1.5, 2.5 m/s,
# with the parallel coordination and with the single TPIK.
# Shows: the parallel scheme holds the tool at 0.5 m/s (mean tool error below 1 cm) and not at 2.5;
# the single TPIK keeps a larger error at every amplitude.
name: ex6_current_amplitude
description: current amplitude against the coordination scheme (exercise 6.1 Q2)
mission: ../ex6.yaml
mode: grid
parameters:
  coordination: [parallel, single]
  disturbances.0.amplitude:
    - [0.5, 0.5, 0, 0, 0, 0]
    - [1.5, 1.5, 0, 0, 0, 0]
    - [2.5, 2.5, 0, 0, 0, 0]
# Tool error statistics from 10 s after the manipulation started (the arm has converged).
metrics:
  - entered.manipulate
  - mean.x.tool_position@manipulate+10
  - max.x.tool_position@manipulate+10
  - joint_limit_margin
  - wall_time
