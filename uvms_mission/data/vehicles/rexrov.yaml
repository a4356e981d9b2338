# RexROV, UUV Simulator's work-class ROV (the SF 30k), written in its own body frame: base_link,
# x forward, y port, z up (frame: flu).
name: rexrov
description: RexROV work-class ROV, 1862.87 kg, 8 thrusters (UUV Simulator)
source: >-
  UUV Simulator (Manhaes et al., Apache-2.0), repository uuvsimulator/uuv_simulator:
  uuv_descriptions/urdf/rexrov_base.xacro (mass, inertia at the origin),
  uuv_descriptions/models/rexrov/urdf/rexrov.gazebo.xacro (volume, centre of buoyancy, added
  mass, linear and quadratic damping, printed negative there, written positive here),
  uuv_descriptions/urdf/rexrov_actuators.xacro (thruster poses, first-order time constant),
  rexrov_default.xacro (fluid density 1028 kg/m^3); after F. Dukan, "ROV Motion Control Systems",
  PhD thesis, NTNU 2014, and V. Berg, MSc thesis, NTNU 2012. Gravity: Gazebo's 9.81 m/s^2.
frame: flu
mass: 1862.87                       # [kg]
center_of_gravity: [0.0, 0.0, 0.0]  # [m] the inertial origin
inertia:                            # [kg m^2] ixx ixy ixz / iyy iyz / izz
  - [525.39, 1.44, 33.41]
  - [1.44, 794.20, 2.6]
  - [33.41, 2.6, 691.23]
# The source prints entry [2][5] as 10.774 and [5][2] as 10.775; both are 10.774 here (symmetric).
added_mass:
  - [779.79, -6.8773, -103.32, 8.5426, -165.54, -7.8033]
  - [-6.8773, 1222.0, 51.29, 409.44, -5.8488, 62.726]
  - [-103.32, 51.29, 3659.9, 6.1112, -386.42, 10.774]
  - [8.5426, 409.44, 6.1112, 534.9, -10.027, 21.019]
  - [-165.54, -5.8488, -386.42, -10.027, 842.69, -1.1162]
  - [-7.8033, 62.726, 10.774, 21.019, -1.1162, 224.32]
linear_damping: [74.82, 69.48, 728.4, 268.8, 309.77, 105.0]
quadratic_damping: [748.22, 992.53, 1821.01, 672.0, 774.44, 523.27]
gravity: 9.81                       # [m/s^2]
center_of_buoyancy: [0.0, 0.0, 0.3] # [m] 30 cm above the CG
buoyancy:
  displaced_volume: 1.83826         # [m^3]
  fluid_density: 1028.0             # [kg/m^3]
# Directions: the x axis of each thruster's pose, rpy in degrees as the source gives it. Limits:
# the description gives no physical limit; its thruster manager (uuv_thruster_manager
# config/rexrov/thruster_manager.yaml) clamps at max_thrust 100000 N, used here.
thrusters:
  - {name: t0, position: [-0.890895, 0.334385, 0.528822], direction: [0.159743, -0.21361, 0.96377],
     force_max: 100000.0, time_constant: 0.05}   # rpy (0, -74.53, -53.21)
  - {name: t1, position: [-0.890895, -0.334385, 0.528822], direction: [0.159743, 0.21361, 0.96377],
     force_max: 100000.0, time_constant: 0.05}   # rpy (0, -74.53, 53.21)
  - {name: t2, position: [0.890895, 0.334385, 0.528822], direction: [-0.159743, -0.21361, 0.96377],
     force_max: 100000.0, time_constant: 0.05}   # rpy (0, -105.47, 53.21)
  - {name: t3, position: [0.890895, -0.334385, 0.528822], direction: [-0.159743, 0.21361, 0.96377],
     force_max: 100000.0, time_constant: 0.05}   # rpy (0, -105.47, -53.21)
  - {name: t4, position: [-0.412125, 0.505415, 0.129], direction: [0.7071067811865476, 0.7071067811865476, 0.0],
     force_max: 100000.0, time_constant: 0.05}   # rpy (0, 0, 45)
  - {name: t5, position: [-0.412125, -0.505415, 0.129], direction: [0.7071067811865476, -0.7071067811865476, 0.0],
     force_max: 100000.0, time_constant: 0.05}   # rpy (0, 0, -45)
  - {name: t6, position: [0.412125, 0.505415, 0.129], direction: [-0.7071067811865476, 0.7071067811865476, 0.0],
     force_max: 100000.0, time_constant: 0.05}   # rpy (0, 0, 135)
  - {name: t7, position: [0.412125, -0.505415, 0.129], direction: [-0.7071067811865476, -0.7071067811865476, 0.0],
     force_max: 100000.0, time_constant: 0.05}   # rpy (0, 0, -135)
# Not from the source: this profile's design choice (poles at 1 rad/s, critically damped).
controller:
  bandwidth: 1.0                    # [rad/s]
  damping_ratio: 1.0
  feed_forward: true
