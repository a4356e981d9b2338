# expect: 5:24: simulation.duration: expected a finite number, got inf
name: infinite
robot: robust
environment: robust_site
simulation: {dt: 0.01, duration: .inf}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
hierarchy: [position]
