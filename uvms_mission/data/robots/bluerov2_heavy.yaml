# BlueROV2 Heavy without an arm: the vehicle alone, its tool frame fixed on the hull.
# The course's 7-DOF arm (1.27 m of reach) is far beyond what this 13.5 kg, 0.457 m vehicle can
# carry, and the dynamic plant does not model an arm's reaction on the vehicle; so no joints. With none,
# the end-effector is the arm base (mounting) and the tool is eTt from there: the front of the hull
# at its bottom, from Blue Robotics' Heavy configuration dimensions (length 457 mm, height 254 mm;
# the origin taken at the hull's centre). The altitude sensor stands for the Ping echosounder.
name: bluerov2_heavy
description: BlueROV2 Heavy, no arm (a tool frame on the hull front); altitude sensor
arm:
  dh: {d: [], a: [], alpha: []}
  joint_limits: {min: [], max: []}
  q0: []
mounting:            # vTb: the arm base, where the tool frame hangs from
  rpy: [0.0, 0.0, 0.0]
  xyz: [0.2285, 0.0, -0.127]
tool:
  rpy: [0.0, 0.0, 0.0]
  xyz: [0.0, 0.0, 0.0]
altitude_sensor:
  range: 50.0        # [m]
dynamics: bluerov2_heavy
