# expect: 9:3: tasks.position: duplicate key (first given on line 8)
name: dup
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
  position: {type: vehicle_position, target: [0, 0, -37]}
hierarchy: [position]
