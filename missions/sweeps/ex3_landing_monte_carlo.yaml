# yaml-language-server: $schema=../../schemas/sweep.schema.json
# Exercise 3.1, Monte Carlo - the success rate of the aligned landing from uncertain starts.
# The initial yaw and the alignment gain are drawn at random; a run succeeds when it completes
# facing the rock to within 0.05 rad. Shows: alignment gains below ~0.25 never align before
# touchdown and gains above ~0.35 always do (133 of 200 runs succeed); the yaw matters little.
name: ex3_landing_monte_carlo
description: success rate of the aligned landing under a random start yaw and alignment gain (exercise 3.1)
mission: ../ex3.yaml
mode: random
n: 200
seed: 1
parameters:
  tasks.alignment.gain: {uniform: [0.02, 1.0]}
  initial_state.pose.5: {normal: [0.5, 0.3], bounds: [-0.3, 1.3]}
overrides: {simulation.log_every: 20}
metrics: [completed, end_time, final.alignment, min_altitude]
success: completed and final.alignment < 0.05
