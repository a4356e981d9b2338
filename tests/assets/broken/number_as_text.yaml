# expect: 5:14: simulation.dt: 'fast': only numbers, pi, + - * / ** and parentheses are allowed
name: number_as_text
robot: robust
environment: robust_site
simulation: {dt: fast, duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
hierarchy: [position]
