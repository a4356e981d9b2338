# expect: 8:3: tasks.position: kind upper needs 'maximum'
name: upper
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36], kind: upper}
hierarchy: [position]
