# expect: 5:13: simulation: unsupported YAML tag !!python/object:os.system; allowed: !!str, !!int, !!float, !!bool, !!null, !!seq, !!map
name: python_tag
robot: robust
environment: robust_site
simulation: !!python/object:os.system {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
hierarchy: [position]
