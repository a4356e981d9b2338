# expect: 6:41: initial_state.pose[5]: not a number or arithmetic expression: 'pi/2 +'
name: expr
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, "pi/2 +"]}
tasks:
  position: {type: vehicle_position, target: [0, 0, -36]}
hierarchy: [position]
