# DexROV: the same MARIS arm model, mounted under the vehicle and hanging downward (course InitUVMS).
name: dexrov
description: DexROV vehicle with the MARIS 7-DOF arm hanging below it; no altitude sensor
arm:
  dh:
    d: [0.283, 0.0, 0.4315, 0.0, 0.42, 0.0, 0.132]
    a: [0.0, 0.0, -0.1455, 0.0, 0.0, 0.0, 0.0]
    alpha: [-1.5707963267948966, 1.5707963267948966, -1.5707963267948966, 1.5707963267948966,
            -1.5707963267948966, 1.5707963267948966, 0.0]
  joint_limits:
    min: [-2.9, -1.6, -2.9, -2.95, -2.9, -1.65, -2.8]
    max: [2.9, 1.65, 2.9, 0.01, 2.9, 1.25, 2.8]
  q0: [-0.0031, 1.2586, 0.0128, -1.2460, 0.0137, -1.4854963267948966, 0.0137]
mounting:            # vTb: R(roll=pi, pitch=0, yaw=pi)
  rpy: [3.141592653589793, 0.0, 3.141592653589793]
  xyz: [0.167, 0.0, -0.43]
tool:
  rpy: [0.0, 0.0, 0.0]
  xyz: [0.0, 0.0, 0.0]
altitude_sensor: null
dynamics: rexrov      # vehicle profile of plant: dynamic (a work-class ROV, uvms_mission/data/vehicles)
