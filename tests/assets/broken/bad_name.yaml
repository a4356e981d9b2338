# expect: 2:1: name: a name is letters, digits, '_', '-' and '.' only, not '/' (it names a folder)
name: missions/escape
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
hierarchy: [position]
