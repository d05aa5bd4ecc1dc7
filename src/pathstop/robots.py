"""Robot models: any robot from its URDF (through Pinocchio) and the built-in ones by name.

:func:`from_urdf` reads a URDF with `Pinocchio <https://github.com/stack-of-tasks/pinocchio>`_
(the ``robots`` extra, ``pip install pathstop[robots]``, imported only when called) and returns
a :class:`UrdfRobot`: the serial chain from a base link to a tip link, its forward kinematics,
Jacobian, joint names and the URDF's position and velocity limits. It implements
:class:`pathstop.Kinematics`, so it gives the TCP figures of :func:`pathstop.stop_map` and
:func:`pathstop.tcp_deviation`. :func:`builtin_robot` gives the robots shipped with the package
(:data:`BUILTIN_ROBOTS`), which need no extra.

Which joints are axes
    The axes are the moving joints on the chain from ``base_link`` to ``tip_link``, in the order
    of the chain, less the joints named in ``locked_joints``. Every other joint (a gripper's
    fingers, a second arm, joints above the base link) is held at its ``locked_joints`` value,
    or else at zero (clipped into its limits); such joints do not move the tip relative to the
    base, so their value changes no figure. Each axis must be a one-degree-of-freedom joint
    (``revolute`` or ``prismatic``); a ``continuous`` joint or a floating base on the chain is
    rejected.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from pathstop._validation import FloatArray, as_float_array, as_trajectory
from pathstop.errors import InvalidInputError, MissingExtraError
from pathstop.kinematics import KR16, Kinematics

__all__ = ["UrdfRobot", "from_urdf", "BUILTIN_ROBOTS", "builtin_robot"]

BUILTIN_ROBOTS: dict[str, str] = {"kr16": "KUKA KR 16-2, 6 axes (pathstop.KR16)"}
"""Robots shipped with the package, by the name ``--robot`` takes, with a short description."""


def builtin_robot(name: str) -> KR16:
    """A built-in robot model by name (see :data:`BUILTIN_ROBOTS`).

    Raises
    ------
    InvalidInputError
        For an unknown name, listing the available ones.
    """
    if name != "kr16":
        raise InvalidInputError(
            f"unknown robot {name!r}; available: {', '.join(BUILTIN_ROBOTS)} "
            "(any other robot: --urdf FILE --tip LINK)"
        )
    return KR16()


def _import_pinocchio() -> Any:
    try:
        import pinocchio
    except ImportError as error:
        raise MissingExtraError("pin", "robots", "a robot from a URDF file") from error
    return pinocchio


def _read_urdf(path: str | Path) -> str:
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise InvalidInputError(f"urdf: cannot read {str(path)!r}: {error}") from error
    except UnicodeDecodeError as error:
        raise InvalidInputError(f"urdf: {str(path)!r} is not a UTF-8 text file") from error
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        raise InvalidInputError(f"urdf: {str(path)!r} is not valid XML: {error}") from error
    if root.tag != "robot":
        raise InvalidInputError(
            f"urdf: {str(path)!r} has the root element <{root.tag}>, a URDF has <robot>"
        )
    return text


def _root_link(urdf_text: str) -> str:
    """The URDF's root link: the one link that is no joint's child."""
    root = ElementTree.fromstring(urdf_text)
    children = {child.get("link") for child in root.findall("joint/child")}
    roots = [link.get("name", "") for link in root.findall("link")]
    roots = [name for name in roots if name not in children]
    if len(roots) != 1:
        raise InvalidInputError(f"urdf: expected one root link, found {len(roots)}: {roots}")
    return roots[0]


class UrdfRobot(Kinematics):
    """A serial chain of a URDF robot over Pinocchio: kinematics, Jacobian, limits.

    Build it with :func:`from_urdf`. It pickles (by its URDF text and arguments), so it can be
    sent to the worker processes of :func:`pathstop.stop_map`.

    Attributes
    ----------
    name
        The URDF's robot name.
    base_link, tip_link
        The chain's links; poses and positions are those of ``tip_link`` in ``base_link``.
    joint_names
        The axes in order (see the module docstring), ``n_axes`` names.
    lower, upper
        Position limits [rad] (or [m] for a prismatic joint) of the URDF, shape ``(n_axes,)``.
    max_velocity
        Velocity limits [rad/s] (or [m/s]) of the URDF, shape ``(n_axes,)``.
    locked_joints
        Every joint that is not an axis with the value it is held at [rad or m].
    """

    def __init__(
        self,
        urdf_text: str,
        tip_link: str,
        base_link: str | None = None,
        locked_joints: Mapping[str, float] | None = None,
        source: str = "<urdf>",
    ) -> None:
        pin = _import_pinocchio()
        self._arguments = (urdf_text, tip_link, base_link, dict(locked_joints or {}), source)
        try:
            full = pin.buildModelFromXML(urdf_text)
        except (RuntimeError, ValueError) as error:
            raise InvalidInputError(f"urdf: Pinocchio cannot read {source!r}: {error}") from error
        tip_frame = self._link_frame(pin, full, tip_link, "tip_link", source)
        base = _root_link(urdf_text) if base_link is None else base_link
        base_frame = self._link_frame(pin, full, base, "base_link", source)
        chain = self._chain(full, tip_frame, base_frame, tip_link, base)
        locked = self._locked_values(full, chain, locked_joints or {}, source)
        to_lock = [index for index in range(1, full.njoints) if index not in chain]
        to_lock += [full.getJointId(name) for name in locked if full.getJointId(name) in chain]
        q_lock = pin.neutral(full)
        for name, value in locked.items():
            q_lock[full.joints[full.getJointId(name)].idx_q] = value
        model = pin.buildReducedModel(full, sorted(set(to_lock)), q_lock) if to_lock else full
        self._pin = pin
        self._model = model
        self._data = model.createData()
        self._tip = model.getFrameId(tip_link, pin.FrameType.BODY)
        self._base = model.getFrameId(base, pin.FrameType.BODY)
        self.name = str(full.name)
        self.base_link = base
        self.tip_link = tip_link
        self.joint_names = tuple(str(model.names[i]) for i in range(1, model.njoints))
        if not self.joint_names:
            raise InvalidInputError(
                f"urdf: {source!r} has no moving joint left between {base!r} and "
                f"{tip_link!r} (locked: {', '.join(locked) or 'none'})"
            )
        self.lower = np.array(model.lowerPositionLimit, dtype=np.float64)
        self.upper = np.array(model.upperPositionLimit, dtype=np.float64)
        self.max_velocity = np.array(model.velocityLimit, dtype=np.float64)
        self.locked_joints = locked
        for array in (self.lower, self.upper, self.max_velocity):
            array.setflags(write=False)
        pin.framesForwardKinematics(model, self._data, pin.neutral(model))
        self._base_inverse = self._data.oMf[self._base].inverse()

    # --------------------------------------------------------------------------------------
    # building

    @staticmethod
    def _link_frame(pin: Any, model: Any, link: str, field: str, source: str) -> int:
        if not isinstance(link, str) or not model.existFrame(link, pin.FrameType.BODY):
            links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
            raise InvalidInputError(
                f"{field} {link!r} is not a link of {source!r}; links: {', '.join(links)}"
            )
        return int(model.getFrameId(link, pin.FrameType.BODY))

    @staticmethod
    def _chain(model: Any, tip: int, base: int, tip_link: str, base_link: str) -> list[int]:
        """Joint indices from the base's joint (exclusive) down to the tip's joint."""

        def ancestors(joint: int) -> list[int]:
            path = []
            while joint != 0:
                path.append(joint)
                joint = int(model.parents[joint])
            return path[::-1]

        tip_path = ancestors(int(model.frames[tip].parentJoint))
        base_joint = int(model.frames[base].parentJoint)
        if base_joint != 0 and base_joint not in tip_path:
            raise InvalidInputError(
                f"base_link {base_link!r} is not between the root and tip_link {tip_link!r}: "
                "the chain must run from the base down to the tip"
            )
        chain = tip_path[tip_path.index(base_joint) + 1 :] if base_joint else tip_path
        for joint in chain:
            if model.joints[joint].nq != 1 or model.joints[joint].nv != 1:
                raise InvalidInputError(
                    f"joint {model.names[joint]!r} on the chain to {tip_link!r} is a "
                    f"{model.joints[joint].shortname()} with {model.joints[joint].nq} "
                    "configuration values; only revolute and prismatic joints can be axes"
                )
        return chain

    @staticmethod
    def _locked_values(
        model: Any, chain: list[int], given: Mapping[str, float], source: str
    ) -> dict[str, float]:
        names = [str(model.names[i]) for i in range(1, model.njoints)]
        for name, value in given.items():
            if name not in names:
                raise InvalidInputError(
                    f"locked_joints: {name!r} is not a joint of {source!r}; joints: "
                    f"{', '.join(names)}"
                )
            index = model.getJointId(name)
            if model.joints[index].nq != 1:
                raise InvalidInputError(
                    f"locked_joints: joint {name!r} has {model.joints[index].nq} configuration "
                    "values; only one-value joints can be locked at a number"
                )
            lower = float(model.lowerPositionLimit[model.joints[index].idx_q])
            upper = float(model.upperPositionLimit[model.joints[index].idx_q])
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
                raise InvalidInputError(f"locked_joints: {name!r} must be a number, got {value!r}")
            if not (math.isfinite(value) and lower <= value <= upper):
                raise InvalidInputError(
                    f"locked_joints: {name!r} = {value!r} is outside its limits "
                    f"[{lower!r}, {upper!r}]"
                )
        locked: dict[str, float] = {}
        for index in range(1, model.njoints):
            name = str(model.names[index])
            if name in given:
                locked[name] = float(given[name])
            elif index not in chain and model.joints[index].nq == 1:
                q = model.joints[index].idx_q
                low, high = model.lowerPositionLimit[q], model.upperPositionLimit[q]
                locked[name] = float(np.clip(0.0, low, high))
        return locked

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        return (UrdfRobot, self._arguments)

    # --------------------------------------------------------------------------------------
    # kinematics

    @property
    def n_axes(self) -> int:
        """Number of axes."""
        return len(self.joint_names)

    def _as_joints(self, q: Any) -> tuple[FloatArray, bool]:
        array = as_float_array(q, "q")
        single = array.ndim == 1
        rows = array.reshape(1, -1) if single else array
        return as_trajectory(rows, "q", self.n_axes), single

    def _pose(self, config: FloatArray) -> Any:
        self._pin.framesForwardKinematics(self._model, self._data, config)
        return self._base_inverse * self._data.oMf[self._tip]

    def fk(self, q: Any) -> FloatArray:
        """Pose of the tip link in the base link.

        Parameters
        ----------
        q
            Joint positions [rad] (or [m]), shape ``(n_axes,)`` or ``(N, n_axes)``.

        Returns
        -------
        numpy.ndarray
            Homogeneous transform(s), shape ``(4, 4)`` or ``(N, 4, 4)``; translation in [m].
        """
        joints, single = self._as_joints(q)
        poses = np.empty((joints.shape[0], 4, 4))
        for row, config in enumerate(joints):
            poses[row] = self._pose(config).homogeneous
        return poses[0] if single else poses

    def tcp_positions(self, q: Any) -> FloatArray:
        """Tip positions [m] in the base link of joint samples: ``(N, n_axes)`` in, ``(N, 3)``."""
        joints = as_trajectory(q, "q", self.n_axes)
        positions = np.empty((joints.shape[0], 3))
        for row, config in enumerate(joints):
            positions[row] = self._pose(config).translation
        return positions

    def jacobian(self, q: Any) -> FloatArray:
        """Geometric Jacobian of the tip in the base link's axes.

        Parameters
        ----------
        q
            Joint positions [rad] (or [m]), shape ``(n_axes,)`` or ``(N, n_axes)``.

        Returns
        -------
        numpy.ndarray
            Shape ``(6, n_axes)`` or ``(N, 6, n_axes)``: rows 0-2 map joint rates to the tip's
            linear velocity [m/s], rows 3-5 to its angular velocity [rad/s], both in the base
            link's axes (the convention of :meth:`pathstop.KR16.jacobian`).
        """
        pin = self._pin
        joints, single = self._as_joints(q)
        rotation = self._base_inverse.rotation
        result = np.empty((joints.shape[0], 6, self.n_axes))
        for row, config in enumerate(joints):
            jac = pin.computeFrameJacobian(
                self._model, self._data, config, self._tip, pin.LOCAL_WORLD_ALIGNED
            )
            result[row, :3] = rotation @ jac[:3]
            result[row, 3:] = rotation @ jac[3:]
        return result[0] if single else result


def from_urdf(
    path: str | Path,
    tip_link: str,
    base_link: str | None = None,
    locked_joints: Mapping[str, float] | None = None,
) -> UrdfRobot:
    """A robot model from a URDF file: the chain from ``base_link`` to ``tip_link``.

    Parameters
    ----------
    path
        The URDF file. Meshes are not read (only the kinematics is needed).
    tip_link
        The link whose origin is the TCP, e.g. ``"tool0"`` (UR) or ``"panda_hand_tcp"``.
    base_link
        The link the poses are expressed in; default the URDF's root link.
    locked_joints
        Joints held at a fixed value [rad or m], e.g. ``{"panda_finger_joint1": 0.04}``; a joint
        named here is never an axis. Joints off the chain are held at zero when not named.

    Returns
    -------
    UrdfRobot
        Axes as described in :mod:`pathstop.robots`.

    Raises
    ------
    MissingExtraError
        If Pinocchio (the ``robots`` extra) is not installed.
    InvalidInputError
        Naming the link, joint or value: an unknown link or joint, a base not above the tip, a
        locked value outside its limits, a chain joint with more than one value.
    """
    _import_pinocchio()
    text = _read_urdf(path)
    return UrdfRobot(text, tip_link, base_link, locked_joints, source=str(path))
