# yaml-language-server: $schema=../../schemas/sweep.schema.json
# Exercise 3.1 Q3 - the alignment gain: 0.05 (very small), 0.5 and 1.
# Shows: with 0.05 the vehicle touches down before it is aligned (final.alignment ~0.4 rad);
# with 0.5 and 1 it lands facing the rock (final.alignment ~0.01 rad).
name: ex3_alignment_gain
description: alignment gain of the aligned landing (exercise 3.1 Q3)
mission: ../ex3.yaml
mode: grid
parameters:
  tasks.alignment.gain: [0.05, 0.5, 1.0]
metrics: [completed, entered.land, end_time, final.alignment, final.landing, min_altitude, wall_time]
