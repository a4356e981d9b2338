# expect: 10:5: tasks.position.gian: unknown field; did you mean 'gain'? valid fields: type, description, gain, max_speed, kind, minimum, maximum, buffer, target
name: unknown_field
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position:
    type: vehicle_position
    gian: 0.3
    target: [0, 0, -36]
hierarchy: [position]
