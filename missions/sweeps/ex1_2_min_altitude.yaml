# yaml-language-server: $schema=../../schemas/sweep.schema.json
# Exercise 1.2 Q3 - minimum altitude of 1, 5 and 10 m over the seamount.
# Shows: with 1 m the target is reached (completed, small final.position); with 5 and 10 m the
# vehicle holds the minimum altitude (last.altitude ~ h_min) and never reaches the target depth.
name: ex1_2_min_altitude
description: minimum altitude of the safe waypoint navigation (exercise 1.2 Q3)
mission: ../ex1_2.yaml
mode: grid
parameters:
  tasks.min_altitude.minimum: [1, 5, 10]
metrics: [completed, end_time, final.position, min_altitude, last.altitude, wall_time]
