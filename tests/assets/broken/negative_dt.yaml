# expect: 5:14: simulation.dt: Input should be greater than 0
name: negative_dt
robot: robust
environment: robust_site
simulation: {dt: -0.1, duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
hierarchy: [position]
