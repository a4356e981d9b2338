# expect: 5:14: simulation.dt: the time step 2 s is longer than the duration 1 s
name: dt_longer
robot: robust
environment: robust_site
simulation: {dt: 2, duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
hierarchy: [position]
