# ROBUST exercises 1-4. No terrain file of the course scene exists; this site is fitted to the
# altitudes the course logs and reports show (see docs/missions.md, "Robots and sites"):
# - a plateau at z = -39.57 around the nodule (x 0..25, y 25..50);
# - along the exercise 1.2 route (x ~ 48..50, y 11.5 .. -12.5) a long seamount ridge whose top
#   leaves 0.8..2 m of altitude at z = -33, so that h_min = 1 is feasible and 5 or 10 m are not.
name: robust_site
description: nodule plateau at z = -39.57 and the exercise 1.2 seamount
seafloor:
  type: composite
  level: -39.57
  hills:
    - {centre: [49.25, 0.0], amplitude: 5.0, sigma: [6.0, 40.0]}    # the seamount ridge
    - {centre: [49.0, 6.0], amplitude: 0.8, sigma: [2.5, 2.5]}      # the sharp bump on the route
points:
  rock: [12.2025, 37.3748, -39.8860]
frames:
  rock_goal: {position: rock, rpy: [0, pi, pi/2]}    # ROBUST tool goal: tool z pointing down
objects:
  - {name: rock, shape: sphere, centre: rock, radius: 0.25}
