"""Robot kinematics for TCP-space checks and figures; the bundled KUKA KR 16-2 model.

The stopping methods work on joint samples only. Kinematics is needed to turn a Cartesian path
into joint samples (the paper's experiments program LIN motions) and to judge a stop where it
matters, at the tool centre point (TCP). :class:`Kinematics` is the one interface every TCP
figure of the package uses (joint samples in, TCP positions out); :class:`KR16` is the built-in
robot and :func:`pathstop.robots.from_urdf` builds any other from its URDF.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from typing import Any, Protocol, runtime_checkable

import numpy as np

from pathstop._validation import FloatArray, as_float_array, as_trajectory, check_finite
from pathstop.checks import path_deviation
from pathstop.errors import InvalidInputError
from pathstop.limits import Limits

__all__ = [
    "Kinematics",
    "KR16",
    "Joint",
    "load_kr16_data",
    "tcp_deviation",
    "IK_POSITION_TOLERANCE",
]

IK_POSITION_TOLERANCE = 1e-9
"""Largest TCP position error [m] accepted from the closed-form inverse kinematics."""

_KR16_RESOURCE = "kuka_kr16_2.json"
_TWO_PI = 2.0 * math.pi


@runtime_checkable
class Kinematics(Protocol):
    """Forward kinematics of a robot's tool centre point: joint samples in, positions out.

    The one kinematics interface of pathstop: :func:`pathstop.stop_map`, :func:`tcp_deviation`
    and the plots take any object with this method (subclassing is optional). The robot models
    of the package, :class:`KR16` and :class:`pathstop.robots.UrdfRobot`, implement it and
    share a wider surface under the same names: ``n_axes``, ``joint_names``, ``lower``,
    ``upper`` and ``max_velocity`` (SI, shape ``(n_axes,)``), ``fk(q)`` (the TCP pose) and
    ``jacobian(q)``.
    """

    def tcp_positions(self, q: Any) -> FloatArray:
        """TCP positions of joint samples.

        Parameters
        ----------
        q
            Joint positions [rad] (or [m] for a prismatic joint), shape ``(N, n_axes)``.

        Returns
        -------
        numpy.ndarray
            TCP positions [m] in the robot's base frame, shape ``(N, 3)``.
        """
        ...


def tcp_deviation(kinematics: Kinematics, q: Any, q_desired: Any) -> FloatArray:
    """Distance of each commanded TCP position to the desired TCP path.

    The desired TCP path is the polyline through the TCP positions of the desired samples
    (the TCP counterpart of :func:`pathstop.path_deviation`).

    Parameters
    ----------
    kinematics
        The robot.
    q
        Commanded joint positions [rad], shape ``(M, n_axes)``.
    q_desired
        Desired joint samples [rad], shape ``(N, n_axes)``.

    Returns
    -------
    numpy.ndarray
        Distance [m] per row of ``q``, shape ``(M,)``.
    """
    if not isinstance(kinematics, Kinematics):
        raise InvalidInputError(
            "kinematics must have a method tcp_positions(q) -> (N, 3) array (a "
            f"pathstop.Kinematics), got {type(kinematics).__name__}"
        )
    return path_deviation(kinematics.tcp_positions(q), kinematics.tcp_positions(q_desired))


@dataclass(frozen=True)
class Joint:
    """One revolute joint of a serial chain: ``T = Trans(origin) * Rot(axis, q)``.

    Attributes
    ----------
    name
        Joint name (``"A1"`` ... ``"A6"`` for the KR 16-2).
    origin
        Translation [m] from the previous joint frame (or the base), shape ``(3,)``.
    axis
        Unit rotation axis in the joint frame, shape ``(3,)``.
    lower, upper
        Position limits [rad].
    max_velocity
        Velocity limit [rad/s].
    """

    name: str
    origin: FloatArray
    axis: FloatArray
    lower: float
    upper: float
    max_velocity: float


def load_kr16_data() -> dict[str, Any]:
    """The bundled KR 16-2 data file (``pathstop/data/kuka_kr16_2.json``) as a dictionary."""
    text = resources.files("pathstop").joinpath("data").joinpath(_KR16_RESOURCE).read_text("utf-8")
    data: dict[str, Any] = json.loads(text)
    return data


def _rotation(axis: FloatArray, angle: FloatArray) -> FloatArray:
    """Rotation matrices about a unit ``axis`` by ``angle`` [rad] (Rodrigues), shape (N, 3, 3)."""
    x, y, z = (float(c) for c in axis)
    c = np.cos(angle)
    s = np.sin(angle)
    t = 1.0 - c
    rot = np.empty(angle.shape + (3, 3))
    rot[..., 0, 0] = t * x * x + c
    rot[..., 0, 1] = t * x * y - s * z
    rot[..., 0, 2] = t * x * z + s * y
    rot[..., 1, 0] = t * x * y + s * z
    rot[..., 1, 1] = t * y * y + c
    rot[..., 1, 2] = t * y * z - s * x
    rot[..., 2, 0] = t * x * z - s * y
    rot[..., 2, 1] = t * y * z + s * x
    rot[..., 2, 2] = t * z * z + c
    return rot


def _rot_y(angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rot_x(angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(angle: float) -> FloatArray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _as_rotation(value: Any, field: str) -> FloatArray:
    rot = as_float_array(value, field)
    if rot.shape != (3, 3):
        raise InvalidInputError(f"{field} must be a 3x3 rotation matrix, got shape {rot.shape}")
    check_finite(rot, field)
    error = float(np.abs(rot.T @ rot - np.eye(3)).max())
    if error > 1e-9 or np.linalg.det(rot) < 0.0:
        raise InvalidInputError(
            f"{field} must be a proper rotation matrix (R^T R = I, det R = +1); "
            f"R^T R deviates from I by {error:.3g}"
        )
    return rot


class KR16(Kinematics):
    """KUKA KR 16-2: forward kinematics, geometric Jacobian and closed-form inverse kinematics.

    Parameters
    ----------
    data
        A robot description with the layout of the bundled ``kuka_kr16_2.json`` (joint origins,
        axes and limits, flange offset, default acceleration and jerk limits, workspace). The
        default reads the copy shipped inside the package.

    Notes
    -----
    The chain is the one of the data file: for each joint ``T = Trans(origin) * Rot(axis, q)``,
    then the TCP (``tool0``) ``= T6 * Trans(flange) * RotY(+pi/2)``. Joint values follow the
    KUKA controller convention (A1, A4 and A6 turn about negative axes).

    The inverse kinematics (:meth:`ik`, :meth:`ik_path`) is closed form: the three wrist axes
    intersect in one point (a spherical wrist), so the wrist centre follows from the TCP pose,
    A1 from its azimuth, A2 and A3 from the planar two-link triangle, and A4, A5, A6 from the
    X-Y-X Euler angles of the wrist rotation. Of the up to eight solutions the one nearest to a
    reference configuration (the previous sample along a path) within the joint limits is
    returned. Every solution is checked by forward kinematics; the TCP position error is of
    the order of 1e-16 m and never accepted above :data:`IK_POSITION_TOLERANCE`.
    """

    def __init__(self, data: Mapping[str, Any] | None = None) -> None:
        raw = load_kr16_data() if data is None else dict(data)
        try:
            joints = tuple(
                Joint(
                    str(j["name"]),
                    np.array(j["origin_xyz"], dtype=np.float64),
                    np.array(j["axis"], dtype=np.float64),
                    float(j["lower"]),
                    float(j["upper"]),
                    float(j["max_velocity"]),
                )
                for j in raw["joints"]
            )
            flange = np.array(raw["flange_xyz"], dtype=np.float64)
            acc = raw["acceleration_and_jerk"]
            max_acceleration = np.array(acc["max_acceleration"], dtype=np.float64)
            max_jerk = np.array(acc["max_jerk"], dtype=np.float64)
            workspace = raw["workspace"]
            tool_orientation = np.array(workspace["tool_orientation_world"], dtype=np.float64)
            home_q = np.radians(np.array(workspace["home_q_deg"], dtype=np.float64))
            home_tcp = np.array(workspace["home_tcp_xyz"], dtype=np.float64)
            cycle_time = float(raw["sample_time"])
        except (KeyError, TypeError, ValueError) as error:
            raise InvalidInputError(
                f"robot data is missing or has a malformed field: {error}"
            ) from error
        if len(joints) != 6:
            raise InvalidInputError(f"robot data must describe 6 joints, got {len(joints)}")
        for joint in joints:
            norm = float(np.linalg.norm(joint.axis))
            if joint.origin.shape != (3,) or joint.axis.shape != (3,) or abs(norm - 1.0) > 1e-12:
                raise InvalidInputError(
                    f"joint {joint.name}: origin_xyz must have 3 entries and axis must be a "
                    f"unit 3-vector, got origin {joint.origin.tolist()}, axis {joint.axis.tolist()}"
                )
        self.name = str(raw.get("name", "KUKA KR 16-2"))
        self.joints = joints
        self.flange = flange
        self.max_acceleration = max_acceleration
        """Default acceleration limits [rad/s^2] of the data file, shape ``(6,)``."""
        self.max_jerk = max_jerk
        """Default jerk limits [rad/s^3] of the data file, shape ``(6,)``."""
        self.tool_orientation = _as_rotation(tool_orientation, "tool_orientation_world")
        """Orientation of the TCP in the workspace (tool pointing down), shape ``(3, 3)``."""
        self.home_q = home_q
        """Home configuration [rad], shape ``(6,)``."""
        self.home_tcp = home_tcp
        """TCP position [m] at home, shape ``(3,)``."""
        self.cycle_time = cycle_time
        """Sample time [s] of the data file (250 Hz, KUKA RSI)."""
        self.lower = np.array([j.lower for j in joints])
        """Lower position limits [rad], shape ``(6,)``."""
        self.upper = np.array([j.upper for j in joints])
        """Upper position limits [rad], shape ``(6,)``."""
        self.max_velocity = np.array([j.max_velocity for j in joints])
        """Velocity limits [rad/s], shape ``(6,)``."""
        self._tool_offset = np.eye(4)
        self._tool_offset[:3, :3] = _rot_y(0.5 * math.pi)
        self._tool_offset[:3, 3] = flange
        for joint in joints:
            joint.origin.setflags(write=False)
            joint.axis.setflags(write=False)
        for array in (
            flange,
            max_acceleration,
            max_jerk,
            self.tool_orientation,
            home_q,
            home_tcp,
            self.lower,
            self.upper,
            self.max_velocity,
            self._tool_offset,
        ):
            array.setflags(write=False)
        self._setup_closed_form()

    @property
    def n_axes(self) -> int:
        """Number of joints (6)."""
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names in axis order (``"A1"`` ... ``"A6"``)."""
        return tuple(joint.name for joint in self.joints)

    def limits(self, cycle_time: float | None = None) -> Limits:
        """The default acceleration and jerk limit set of the data file.

        Parameters
        ----------
        cycle_time
            Cycle time [s]; default the data file's sample time (0.004 s).
        """
        t0 = self.cycle_time if cycle_time is None else cycle_time
        return Limits(self.max_acceleration, self.max_jerk, t0)

    # ----------------------------------------------------------------------------------------
    # forward kinematics

    def _as_joints(self, q: Any, field: str = "q") -> tuple[FloatArray, bool]:
        array = as_float_array(q, field)
        single = array.ndim == 1
        return as_trajectory(array.reshape(1, -1) if single else array, field, 6), single

    def joint_frames(self, q: Any) -> FloatArray:
        """Poses of the six joint frames (after each joint's rotation).

        Parameters
        ----------
        q
            Joint positions [rad], shape ``(6,)`` or ``(N, 6)``.

        Returns
        -------
        numpy.ndarray
            Homogeneous transforms, shape ``(6, 4, 4)`` or ``(N, 6, 4, 4)``; translations in [m].
        """
        joints, single = self._as_joints(q)
        n = joints.shape[0]
        frames = np.empty((n, 6, 4, 4))
        current = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
        for index, joint in enumerate(self.joints):
            local = np.zeros((n, 4, 4))
            local[:, :3, :3] = _rotation(joint.axis, joints[:, index])
            local[:, :3, 3] = joint.origin
            local[:, 3, 3] = 1.0
            current = current @ local
            frames[:, index] = current
        return frames[0] if single else frames

    def fk(self, q: Any) -> FloatArray:
        """Pose of the TCP (``tool0``) in the base frame.

        Parameters
        ----------
        q
            Joint positions [rad], shape ``(6,)`` or ``(N, 6)``.

        Returns
        -------
        numpy.ndarray
            Homogeneous transform(s), shape ``(4, 4)`` or ``(N, 4, 4)``; translation in [m].
        """
        frames = self.joint_frames(q)
        result: FloatArray = frames[..., 5, :, :] @ self._tool_offset
        return result

    def tcp_positions(self, q: Any) -> FloatArray:
        """TCP positions [m] of joint samples [rad]: shape ``(N, 6)`` in, ``(N, 3)`` out."""
        joints = as_trajectory(q, "q", 6)
        result: FloatArray = self.fk(joints)[:, :3, 3]
        return result

    def jacobian(self, q: Any) -> FloatArray:
        """Geometric Jacobian of the TCP in the base frame.

        Parameters
        ----------
        q
            Joint positions [rad], shape ``(6,)`` or ``(N, 6)``.

        Returns
        -------
        numpy.ndarray
            Shape ``(6, 6)`` or ``(N, 6, 6)``: rows 0-2 map joint rates [rad/s] to the TCP's
            linear velocity [m/s], rows 3-5 to its angular velocity [rad/s], both in base axes.
        """
        joints, single = self._as_joints(q)
        frames = self.joint_frames(joints)
        tcp = (frames[:, 5] @ self._tool_offset)[:, :3, 3]
        axes = np.empty((joints.shape[0], 6, 3))
        for index, joint in enumerate(self.joints):
            axes[:, index] = frames[:, index, :3, :3] @ joint.axis
        origins = frames[:, :, :3, 3]
        jac = np.empty((joints.shape[0], 6, 6))
        jac[:, :3, :] = np.cross(axes, tcp[:, None, :] - origins).transpose(0, 2, 1)
        jac[:, 3:, :] = axes.transpose(0, 2, 1)
        return jac[0] if single else jac

    # ----------------------------------------------------------------------------------------
    # inverse kinematics (closed form, spherical wrist)

    def _setup_closed_form(self) -> None:
        j = self.joints
        expected = ("z", "y", "y", "x", "y", "x")
        for joint, name in zip(j, expected):
            axis = {"x": 0, "y": 1, "z": 2}[name]
            if abs(abs(float(joint.axis[axis])) - 1.0) > 1e-12:
                raise InvalidInputError(
                    f"closed-form IK needs joint {joint.name} to turn about +-{name}, "
                    f"got axis {joint.axis.tolist()}"
                )
        for joint in j[4:]:
            if np.any(joint.origin != 0.0):
                raise InvalidInputError(
                    f"closed-form IK needs a spherical wrist: origin of joint {joint.name} "
                    f"must be zero, got {joint.origin.tolist()}"
                )
        for joint in j[1:4]:
            if joint.origin[1] != 0.0:
                raise InvalidInputError(
                    f"closed-form IK needs the arm in one plane: origin y of joint {joint.name} "
                    f"must be zero, got {joint.origin[1]}"
                )
        if np.any(j[0].origin[:2] != 0.0) or j[1].origin[2] != 0.0 or j[2].origin[2] != 0.0:
            raise InvalidInputError(
                "closed-form IK needs A1 on the base z axis and A2, A3 origins with z = 0"
            )
        # theta_i = sign_i * q_i is the angle about the positive coordinate axis.
        self._sign = [
            float(joint.axis[{"x": 0, "y": 1, "z": 2}[name]]) for joint, name in zip(j, expected)
        ]
        self._d1 = float(j[0].origin[2])  # height of A2 above the base [m]
        self._a1 = float(j[1].origin[0])  # A1 to A2 offset [m]
        self._a2 = float(j[2].origin[0])  # upper arm A2 -> A3 [m]
        forearm = j[3].origin
        self._forearm = math.hypot(float(forearm[0]), float(forearm[2]))  # A3 -> wrist [m]
        self._forearm_angle = math.atan2(float(forearm[2]), float(forearm[0]))

    def _arm_solutions(self, wrist: FloatArray) -> list[tuple[float, float, float]]:
        """Angles (theta1, theta2, theta3) [rad] about the positive axes placing the wrist."""
        solutions: list[tuple[float, float, float]] = []
        azimuth = math.atan2(float(wrist[1]), float(wrist[0]))
        for theta1 in (azimuth, azimuth + math.pi):
            radial = math.cos(theta1) * float(wrist[0]) + math.sin(theta1) * float(wrist[1])
            x = radial - self._a1
            z = float(wrist[2]) - self._d1
            a2, length = self._a2, self._forearm
            cos_gamma = (x * x + z * z - a2 * a2 - length * length) / (2.0 * a2 * length)
            if abs(cos_gamma) > 1.0:
                continue
            for gamma in (math.acos(cos_gamma), -math.acos(cos_gamma)):
                # In the arm plane, Ry(theta) turns by psi = -theta (x towards z positive).
                psi2 = math.atan2(z, x) - math.atan2(
                    length * math.sin(gamma), a2 + length * math.cos(gamma)
                )
                psi3 = gamma - self._forearm_angle
                solutions.append((theta1, -psi2, -psi3))
        return solutions

    @staticmethod
    def _wrist_solutions(
        wrist_rotation: FloatArray, theta4_reference: float
    ) -> list[tuple[float, float, float]]:
        """Angles (theta4, theta5, theta6) with ``Rx(t4) Ry(t5) Rx(t6) = wrist_rotation``."""
        m = wrist_rotation
        sin5 = math.hypot(float(m[0, 1]), float(m[0, 2]))
        cos5 = float(m[0, 0])
        if sin5 < 1e-12:  # wrist singularity: only theta4 + theta6 (or -) is defined
            theta4 = theta4_reference
            theta5 = 0.0 if cos5 > 0.0 else math.pi
            rot = _rot_x(-theta4) @ m @ _rot_y(-theta5)
            theta6 = math.atan2(float(rot[2, 1]), float(rot[1, 1]))
            return [(theta4, theta5, theta6)]
        result = []
        for sign in (1.0, -1.0):
            theta5 = math.atan2(sign * sin5, cos5)
            theta4 = math.atan2(sign * float(m[1, 0]), -sign * float(m[2, 0]))
            theta6 = math.atan2(sign * float(m[0, 1]), sign * float(m[0, 2]))
            result.append((theta4, theta5, theta6))
        return result

    def _nearest_in_limits(self, angles: FloatArray, reference: FloatArray) -> FloatArray | None:
        """Shift each angle by multiples of 2 pi to lie nearest to ``reference`` within limits."""
        result = np.empty(6)
        for i in range(6):
            base = angles[i] + _TWO_PI * round((reference[i] - angles[i]) / _TWO_PI)
            candidates = [base + _TWO_PI * shift for shift in (0, -1, 1)]
            inside = [c for c in candidates if self.lower[i] <= c <= self.upper[i]]
            if not inside:
                return None
            result[i] = min(inside, key=lambda c: abs(c - reference[i]))
        return result

    def ik_solutions(self, position: Any, orientation: Any = None) -> FloatArray:
        """Every closed-form solution within the joint limits for one TCP pose.

        Parameters
        ----------
        position
            TCP position [m] in the base frame, shape ``(3,)``.
        orientation
            TCP orientation, a rotation matrix of shape ``(3, 3)``; default
            :attr:`tool_orientation` (tool pointing down).

        Returns
        -------
        numpy.ndarray
            Joint positions [rad], shape ``(M, 6)`` with ``M <= 8`` (``M = 0`` if the pose is
            out of reach), each angle taken nearest to :attr:`home_q` within the limits.
        """
        return self._solutions(position, orientation, self.home_q)

    def _solutions(self, position: Any, orientation: Any, reference: FloatArray) -> FloatArray:
        target = as_float_array(position, "position")
        if target.shape != (3,):
            raise InvalidInputError(f"position must have shape (3,), got {target.shape}")
        check_finite(target, "position")
        rotation = (
            self.tool_orientation
            if orientation is None
            else _as_rotation(orientation, "orientation")
        )
        pose = np.eye(4)
        pose[:3, :3] = rotation
        pose[:3, 3] = target
        flange_pose = pose @ np.linalg.inv(self._tool_offset)
        wrist = flange_pose[:3, 3]
        found = []
        sign = self._sign
        for theta1, theta2, theta3 in self._arm_solutions(wrist):
            arm_rotation = _rot_z(theta1) @ _rot_y(theta2 + theta3)
            wrist_rotation = arm_rotation.T @ flange_pose[:3, :3]
            theta4_reference = float(reference[3]) * sign[3]
            for theta4, theta5, theta6 in self._wrist_solutions(wrist_rotation, theta4_reference):
                thetas = np.array([theta1, theta2, theta3, theta4, theta5, theta6])
                q = self._nearest_in_limits(thetas * np.array(sign), reference)
                if q is not None:
                    found.append(q)
        if not found:
            return np.empty((0, 6))
        solutions = np.array(found)
        error = np.linalg.norm(self.fk(solutions)[:, :3, 3] - target, axis=1)
        keep: FloatArray = solutions[error <= IK_POSITION_TOLERANCE]
        return keep

    def ik(self, position: Any, orientation: Any = None, q_reference: Any = None) -> FloatArray:
        """Joint positions for one TCP pose: the solution nearest to a reference.

        Parameters
        ----------
        position
            TCP position [m] in the base frame, shape ``(3,)``.
        orientation
            TCP orientation (rotation matrix, shape ``(3, 3)``); default
            :attr:`tool_orientation`.
        q_reference
            Configuration [rad] to stay near, shape ``(6,)``; default :attr:`home_q`.

        Returns
        -------
        numpy.ndarray
            Joint positions [rad], shape ``(6,)``.

        Raises
        ------
        InvalidInputError
            If the pose is out of reach or every solution violates a joint position limit.
        """
        reference = self.home_q if q_reference is None else as_float_array(q_reference, "q")
        if reference.shape != (6,):
            raise InvalidInputError(f"q_reference must have shape (6,), got {reference.shape}")
        solutions = self._solutions(position, orientation, reference)
        if solutions.shape[0] == 0:
            raise InvalidInputError(
                f"position {np.asarray(position).tolist()} [m] with the given orientation is out "
                "of reach of the KR 16-2 or outside its joint limits"
            )
        nearest: FloatArray = solutions[np.argmin(np.abs(solutions - reference).max(axis=1))]
        return nearest

    def ik_path(self, positions: Any, orientation: Any = None, q_start: Any = None) -> FloatArray:
        """Joint samples for a sampled Cartesian path at fixed tool orientation.

        Each sample takes the closed-form solution nearest to the previous one (the first,
        the one nearest to ``q_start``), so the joint trajectory stays on one branch.

        Parameters
        ----------
        positions
            TCP positions [m], shape ``(N, 3)``.
        orientation
            Fixed TCP orientation (shape ``(3, 3)``); default :attr:`tool_orientation`.
        q_start
            Reference configuration for the first sample [rad], default :attr:`home_q`.

        Returns
        -------
        numpy.ndarray
            Joint samples [rad], shape ``(N, 6)``.

        Raises
        ------
        InvalidInputError
            Naming the first row that is out of reach.
        """
        points = as_trajectory(positions, "positions", 3)
        reference = self.home_q if q_start is None else as_float_array(q_start, "q_start")
        result = np.empty((points.shape[0], 6))
        for row, point in enumerate(points):
            try:
                reference = self.ik(point, orientation, reference)
            except InvalidInputError as error:
                raise InvalidInputError(f"positions row {row}: {error}") from error
            result[row] = reference
        return result
