# expect: 8:44: tasks.align.target: unknown point 'rok' in site robust_site; did you mean 'rock'? valid choices: rock, rock_goal
name: unknown_point
robot: robust
environment: robust_site
simulation: {duration: 1}
initial_state: {pose: [0, 0, -35, 0, 0, 0]}
tasks:
  align: {type: alignment, kind: equality, target: rok}
hierarchy: [align]
