# expect: 8:14: tasks.position.type: unknown task type 'vehicle_positon'; did you mean 'vehicle_position'? valid choices: {task_types}
name: unknown_type
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  position: {type: vehicle_positon, target: [0, 0, -36]}
hierarchy: [position]
