"""The frame tree: quaternions of rotations, and the chain of transforms against the robot model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.foxglove_decoding import rotation_from_quaternion
from uvms_mission.export.frame_tree import (
    ARM_BASE,
    TOOL,
    VEHICLE,
    WORLD,
    FrameTree,
    compose,
    goal_frames,
    link_frame,
    pose_matrix,
    quaternions_from_rotations,
)
from uvms_mission.formats.robot_file import load_robot
from uvms_mission.math.geometry import rotation_from_rpy, rotation_from_vector


class _Q:
    def __init__(self, x, y, z, w):
        self.x, self.y, self.z, self.w = x, y, z, w


def _rotations():
    rng = np.random.default_rng(7)
    rotations = [rotation_from_vector(rng.normal(size=3) * rng.uniform(0, math.pi)) for _ in range(200)]
    # Half turns about each axis and a diagonal: the trace is -1, every branch of the pivot.
    for axis in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, 1], [1, 1, 1]):
        axis = np.array(axis, dtype=float)
        rotations.append(rotation_from_vector(math.pi * axis / np.linalg.norm(axis)))
    return [*rotations, np.eye(3)]


def test_quaternions_give_back_their_rotation():
    rotations = _rotations()
    quaternions = quaternions_from_rotations(np.array(rotations))
    assert quaternions.shape == (len(rotations), 4)
    for R, (x, y, z, w) in zip(rotations, quaternions, strict=True):
        assert math.isclose(x * x + y * y + z * z + w * w, 1.0, abs_tol=1e-15)
        assert w >= 0.0
        assert np.max(np.abs(rotation_from_quaternion(_Q(x, y, z, w)) - R)) < 1e-14
    # One matrix or many: the same numbers.
    assert np.array_equal(quaternions_from_rotations(rotations[3]), quaternions[3])


@pytest.mark.parametrize("robot_name", ["robust", "dexrov"])
def test_the_chain_is_the_model_tool_pose(robot_name):
    robot = load_robot(robot_name)
    tree = FrameTree(robot)
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = rng.uniform(robot.joint_min, robot.joint_max)
        pose = np.concatenate([rng.uniform(-40, 40, 3), rng.uniform(-math.pi, math.pi, 3) * [1, 0.45, 1]])
        edges = tree.edges(q, pose)
        assert np.max(np.abs(compose(edges, TOOL) - robot.wTt(q, pose))) < 1e-12
        assert np.max(np.abs(compose(edges, ARM_BASE) - robot.wTv(pose) @ robot.vTb)) < 1e-12
        assert np.max(np.abs(compose(edges, link_frame(robot.joint_count)) - robot.wTv(pose) @ robot.vTe(q))) < 1e-12
    # Many states at once: the same transforms as one at a time.
    qs = rng.uniform(robot.joint_min, robot.joint_max, (5, robot.joint_count))
    poses = rng.uniform(-1, 1, (5, 6))
    many = tree.matrices(qs, poses)
    for k in range(5):
        assert np.array_equal(many[k], np.array([edge.matrix for edge in tree.edges(qs[k], poses[k])]))
    names = [edge.child for edge in edges]
    assert names == [VEHICLE, ARM_BASE, *(link_frame(i + 1) for i in range(robot.joint_count)), TOOL]
    assert edges[0].parent == WORLD


def test_each_link_frame_sits_at_the_model_link_origin():
    robot = load_robot("robust")
    tree = FrameTree(robot)
    q = np.linspace(-0.8, 0.9, robot.joint_count)
    edges = tree.edges(q, np.zeros(6))
    origins_in_base = robot.arm_link_origins(q)  # base, each DH frame, tool: in <b>
    base = compose(edges, ARM_BASE)
    for index in range(robot.joint_count):
        in_base = np.linalg.solve(base, compose(edges, link_frame(index + 1)))[:3, 3]
        # arm_link_origins lists the origins of the frames *before* each joint, then the end-effector.
        assert np.allclose(in_base, origins_in_base[index + 1], atol=1e-12)


def test_goal_frames_come_from_the_scene_tasks():
    tasks = [
        {"id": "grab", "type": "tool_position", "goal_position": [1.0, 2.0, -3.0], "goal_rpy": [0.1, -0.2, 0.3]},
        {"id": "go", "type": "vehicle_position", "target": [4.0, 5.0, -6.0]},
        {"id": "look", "type": "alignment", "target": [0.0, 0.0, 0.0]},
    ]
    frames = goal_frames(tasks)
    assert set(frames) == {"goal/grab", "target/go"}
    expected = np.eye(4)
    expected[:3, :3] = rotation_from_rpy(0.1, -0.2, 0.3)
    expected[:3, 3] = [1.0, 2.0, -3.0]
    assert np.max(np.abs(frames["goal/grab"] - expected)) < 1e-15
    assert np.array_equal(frames["target/go"], pose_matrix([4.0, 5.0, -6.0], [0.0, 0.0, 0.0]))
    tree = FrameTree(load_robot("robust"), frames)
    assert tree.frames[-2:] == ["goal/grab", "target/go"]
