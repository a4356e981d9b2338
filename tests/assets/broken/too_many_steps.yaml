# expect: 7:3: simulation.duration: 1e+06 s at dt = 1e-09 s is 1e+15 steps; the limit is 10000000 (--max-steps)
name: too_many_steps
robot: robust
environment: robust_site
simulation:
  dt: 1.0e-9
  duration: 1.0e+6
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
hierarchy: [position]
