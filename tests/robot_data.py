"""The URDFs of example-robot-data (the `examples` extra) and a URDF chain evaluated by hand."""

from __future__ import annotations

import importlib.metadata
import math
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pytest

URDFS = {
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
}

UR5_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
"""The UR5's axes in the order of its URDF's chain from ``world`` to ``tool0``."""


def urdf_path(robot: str) -> Path:
    """Path of a URDF of example-robot-data; skips the test if the package is missing."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data (the `examples` extra) is not installed")
    path = (
        Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))) / URDFS[robot]
    )
    if not path.is_file():
        pytest.skip(f"example-robot-data has no {URDFS[robot]}")
    return path


def urdf_joints(path: Path) -> dict[str, dict]:
    """Every joint of a URDF as written: type, parent, child, origin, axis, limits."""
    root = ElementTree.parse(path).getroot()
    joints = {}
    for joint in root.findall("joint"):
        origin = joint.find("origin")
        axis = joint.find("axis")
        limit = joint.find("limit")
        joints[joint.get("name")] = {
            "type": joint.get("type"),
            "parent": joint.find("parent").get("link"),
            "child": joint.find("child").get("link"),
            "xyz": [
                float(v)
                for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()
            ],
            "rpy": [
                float(v)
                for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()
            ],
            "axis": [float(v) for v in (axis.get("xyz") if axis is not None else "1 0 0").split()],
            "limit": None if limit is None else {k: float(v) for k, v in limit.attrib.items()},
        }
    return joints


def _rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis / np.linalg.norm(axis)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def link_pose(path: Path, link: str, values: dict[str, float]) -> np.ndarray:
    """Pose of `link` in the URDF's root by the URDF's own formula, joint values by name."""
    joints = urdf_joints(path)
    by_child = {j["child"]: (name, j) for name, j in joints.items()}
    pose = np.eye(4)
    while link in by_child:
        name, joint = by_child[link]
        local = np.eye(4)
        local[:3, :3] = _rpy(*joint["rpy"])
        local[:3, 3] = joint["xyz"]
        motion = np.eye(4)
        value = values.get(name, 0.0)
        if joint["type"] in ("revolute", "continuous"):
            motion[:3, :3] = _axis_angle(np.array(joint["axis"]), value)
        elif joint["type"] == "prismatic":
            motion[:3, 3] = value * np.array(joint["axis"]) / np.linalg.norm(joint["axis"])
        pose = local @ motion @ pose
        link = joint["parent"]
    return pose


def random_configurations(robot, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper, size=(n, robot.n_axes))
