# DexROV exercises 5-6: a pipe lying on a flat floor. The pipe axis is along world x (the course
# never states it; the vehicle approaches it along y).
name: dexrov_site
description: pipe of radius 0.3 m (axis along world x) resting on a flat floor
seafloor:
  type: plane
  level: -31.77
points:
  pipe_centre: [-1.94, 10.66, -31.47]
  pipe_goal: [-1.94, 10.66, -30.87]        # 0.6 m above the pipe axis, 0.3 m above its top
frames:
  pipe_goal: {position: pipe_goal, rpy: [pi, 0, 0]}
objects:
  - {name: pipe, shape: cylinder, centre: pipe_centre, radius: 0.3, axis: [1, 0, 0], length: 6.0}
