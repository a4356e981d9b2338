# BlueROV2 Heavy (Blue Robotics, 8 T200 thrusters), Fossen's body frame (x forward, y starboard, z down).
name: bluerov2_heavy
description: BlueROV2 Heavy, 13.5 kg, 8 thrusters (von Benzon et al. 2022)
source: >-
  M. von Benzon, F. F. Sorensen, E. Uth, J. Jouffroy, J. Liniger, S. Pedersen, "An Open-Source
  Benchmark Simulator: Control of a BlueROV2 Underwater Robot", J. Mar. Sci. Eng. 10(12):1898,
  2022, Table A1 (hydrodynamic derivatives printed without their minus signs; written positive
  here). Thruster layout: Table A1's rotation recipe, positions (0.156, 0.111, 0.085) m and
  (0.120, 0.218, 0) m turned about z; horizontal directions (1, -1, 0)/sqrt(2) turned by
  0, pi/2, 3pi/2, pi: the table's third angle, 3pi/4, breaks the layout's symmetry (it points
  thruster 3 sideways) and is taken as 3pi/2, the angle of the point-symmetric twin of
  thruster 2. The positions below are the table's rotations rounded to the millimetre.
frame: frd
mass: 13.5                          # [kg]
center_of_gravity: [0.0, 0.0, 0.0]  # [m] CG at the origin
inertia: [0.26, 0.23, 0.37]         # [kg m^2] Ix, Iy, Iz
added_mass: [6.36, 7.12, 18.68, 0.189, 0.135, 0.222]   # X_u', Y_v', Z_w' [kg]; K_p', M_q', N_r' [kg m^2]
linear_damping: [13.7, 0.0, 33.0, 0.0, 0.8, 0.0]       # [N s/m, N m s/rad]
quadratic_damping: [141.0, 217.0, 190.0, 1.19, 0.47, 1.5]   # [N s^2/m^2, N m s^2/rad^2]
gravity: 9.82                       # [m/s^2] as in the paper
center_of_buoyancy: [0.0, 0.0, -0.01]   # [m] 1 cm above the CG
buoyancy:
  displaced_volume: 0.0134          # [m^3]
  fluid_density: 1000.0             # [kg/m^3]
# Thrust limit: about 30 N per T200 in the paper's model, used both ways. Time constant: the
# paper gives none; 0.05 s is UUV Simulator's first-order thruster time constant
# (rexrov_actuators.xacro), an assumption here.
thrusters:
  - {name: t1, position: [0.156, 0.111, 0.085], direction: [0.7071067811865476, -0.7071067811865476, 0.0],
     force_max: 30.0, time_constant: 0.05}
  - {name: t2, position: [0.156, -0.111, 0.085], direction: [0.7071067811865476, 0.7071067811865476, 0.0],
     force_max: 30.0, time_constant: 0.05}
  - {name: t3, position: [-0.156, 0.111, 0.085], direction: [-0.7071067811865476, -0.7071067811865476, 0.0],
     force_max: 30.0, time_constant: 0.05}
  - {name: t4, position: [-0.156, -0.111, 0.085], direction: [-0.7071067811865476, 0.7071067811865476, 0.0],
     force_max: 30.0, time_constant: 0.05}
  - {name: t5, position: [0.120, 0.218, 0.0], direction: [0.0, 0.0, -1.0], force_max: 30.0, time_constant: 0.05}
  - {name: t6, position: [0.120, -0.218, 0.0], direction: [0.0, 0.0, -1.0], force_max: 30.0, time_constant: 0.05}
  - {name: t7, position: [-0.120, 0.218, 0.0], direction: [0.0, 0.0, -1.0], force_max: 30.0, time_constant: 0.05}
  - {name: t8, position: [-0.120, -0.218, 0.0], direction: [0.0, 0.0, -1.0], force_max: 30.0, time_constant: 0.05}
# Not from the source: this profile's design choice (poles at 2 rad/s, critically damped).
controller:
  bandwidth: 2.0                    # [rad/s]
  damping_ratio: 1.0
  feed_forward: true
