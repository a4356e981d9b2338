# A 2 x 2 grid over the small test mission, shortened.
name: sweep_small
mission: small.yaml
mode: grid
parameters:
  tasks.position.gain: [0.4, 0.8]
  tasks.position.target:
    - [10.5, 36.5, -37.5]
    - [10.8, 36.0, -37.2]
overrides:
  simulation.duration: 15
metrics: [completed, end_time, entered.stop, final.position, mean.x.position, min.z, wall_time]
