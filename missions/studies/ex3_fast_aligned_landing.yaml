# yaml-language-server: $schema=../../schemas/study.schema.json
# Exercise 3.1 Q3, tuned - the earliest touchdown that still faces the rock.
# Searches the alignment and landing gains (log scale) for the earliest end of the mission, counting
# only trials that complete with the vehicle aligned to within 0.05 rad at touchdown. Shows: the
# landing gain sets the time (16.7 s at the mission's 0.5, 13.8 s near 2); alignment gains below
# ~0.45 touch down before the vehicle has turned (infeasible).
name: ex3_fast_aligned_landing
description: alignment and landing gains for the earliest aligned touchdown (exercise 3.1 Q3)
mission: ../ex3.yaml
parameters:
  tasks.alignment.gain: {low: 0.05, high: 2.0, log: true}
  tasks.landing.gain: {low: 0.1, high: 2.0, log: true}
minimize: end_time
constraint: completed and final.alignment < 0.05
trials: 40
batch: 4
sampler: tpe
seed: 1
metrics: [completed, end_time, entered.land, final.alignment, final.landing, min_altitude]
