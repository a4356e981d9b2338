# expect: 8:3: tasks.position: Input tag 'vehicle_positon' found using 'type' does not match any of the expected tags: 'vehicle_position', 'vehicle_orientation', 'horizontal_attitude', 'minimum_altitude', 'altitude', 'alignment', 'tool_position', 'tool_orientation', 'vehicle_null_velocity', 'vehicle_velocity', 'joint_limits', 'manipulability', 'preferred_shape'
name: unknown_type
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_positon, target: [0, 0, -36]}
hierarchy: [position]
