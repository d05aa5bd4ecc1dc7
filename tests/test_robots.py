import pickle

import numpy as np
import pytest

import pathstop
from pathstop.robots import BUILTIN_ROBOTS, builtin_robot, from_urdf
from robot_data import UR5_JOINTS, link_pose, random_configurations, urdf_joints, urdf_path

pin = pytest.importorskip("pinocchio")

TIPS = {"ur5": "tool0", "panda": "panda_hand_tcp"}
PANDA_FINGERS = {"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04}


def robot_of(name):
    locked = PANDA_FINGERS if name == "panda" else None
    return from_urdf(urdf_path(name), TIPS[name], locked_joints=locked)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_fk_equals_pinocchio_on_the_whole_urdf(name):
    robot = robot_of(name)
    model = pin.buildModelFromUrdf(str(urdf_path(name)))
    data = model.createData()
    frame = model.getFrameId(TIPS[name], pin.FrameType.BODY)
    for config in random_configurations(robot, 50, seed=1):
        q_full = pin.neutral(model)
        for joint, value in zip(robot.joint_names, config):
            q_full[model.joints[model.getJointId(joint)].idx_q] = value
        for joint, value in robot.locked_joints.items():
            q_full[model.joints[model.getJointId(joint)].idx_q] = value
        pin.framesForwardKinematics(model, data, q_full)
        expected = data.oMf[frame].homogeneous
        np.testing.assert_allclose(robot.fk(config), expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(
            robot.tcp_positions(config[None]), expected[None, :3, 3], rtol=0, atol=1e-12
        )


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_fk_equals_the_urdf_chain_evaluated_by_hand(name):
    robot = robot_of(name)
    configs = random_configurations(robot, 20, seed=2)
    poses = robot.fk(configs)
    for config, pose in zip(configs, poses):
        values = dict(zip(robot.joint_names, config)) | robot.locked_joints
        np.testing.assert_allclose(
            pose, link_pose(urdf_path(name), TIPS[name], values), rtol=0, atol=1e-12
        )


def test_the_axes_are_the_chain_joints_and_the_fingers_are_held():
    panda = robot_of("panda")
    assert panda.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert panda.locked_joints == PANDA_FINGERS
    assert panda.base_link == "panda_link0" and panda.n_axes == 7
    ur5 = robot_of("ur5")
    assert ur5.joint_names == UR5_JOINTS
    assert ur5.base_link == "world"


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_limits_are_the_urdfs(name):
    robot = robot_of(name)
    joints = urdf_joints(urdf_path(name))
    for axis, joint in enumerate(robot.joint_names):
        limit = joints[joint]["limit"]
        assert robot.lower[axis] == limit["lower"]
        assert robot.upper[axis] == limit["upper"]
        assert robot.max_velocity[axis] == limit["velocity"]


def test_a_locked_chain_joint_is_held_at_its_value():
    path = urdf_path("panda")
    locked = dict(PANDA_FINGERS, panda_joint7=0.5)
    six = from_urdf(path, "panda_hand_tcp", locked_joints=locked)
    seven = robot_of("panda")
    assert six.joint_names == seven.joint_names[:6]
    configs = random_configurations(six, 10, seed=3)
    full = np.hstack([configs, np.full((10, 1), 0.5)])
    np.testing.assert_allclose(six.fk(configs), seven.fk(full), rtol=0, atol=1e-15)


def test_a_base_link_expresses_the_pose_in_that_link():
    path = urdf_path("panda")
    seven = robot_of("panda")
    arm = from_urdf(path, "panda_hand_tcp", base_link="panda_link2", locked_joints=PANDA_FINGERS)
    assert arm.joint_names == seven.joint_names[2:]
    for config in random_configurations(seven, 10, seed=4):
        values = dict(zip(seven.joint_names, config)) | PANDA_FINGERS
        expected = np.linalg.inv(link_pose(path, "panda_link2", values)) @ link_pose(
            path, "panda_hand_tcp", values
        )
        np.testing.assert_allclose(arm.fk(config[2:]), expected, rtol=0, atol=1e-12)


def rotation_log(rot):
    angle = np.arccos(np.clip((np.trace(rot) - 1) / 2, -1, 1))
    if angle < 1e-12:
        return np.zeros(3)
    axis = np.array([rot[2, 1] - rot[1, 2], rot[0, 2] - rot[2, 0], rot[1, 0] - rot[0, 1]])
    return angle * axis / (2 * np.sin(angle))


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_jacobian_matches_finite_differences_of_fk(name):
    robot = robot_of(name)
    for config in random_configurations(robot, 5, seed=5):
        jac = robot.jacobian(config)
        assert jac.shape == (6, robot.n_axes)
        numeric = np.empty_like(jac)
        h = 1e-6
        for i in range(robot.n_axes):
            step = np.zeros(robot.n_axes)
            step[i] = h
            plus, minus = robot.fk(config + step), robot.fk(config - step)
            numeric[:3, i] = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
            numeric[3:, i] = rotation_log(plus[:3, :3] @ minus[:3, :3].T) / (2 * h)
        np.testing.assert_allclose(jac, numeric, atol=1e-8)
    batch = random_configurations(robot, 3, seed=6)
    np.testing.assert_array_equal(robot.jacobian(batch)[1], robot.jacobian(batch[1]))


def test_pickles_and_runs_a_stop_map_in_worker_processes():
    robot = robot_of("ur5")
    copy = pickle.loads(pickle.dumps(robot))
    configs = random_configurations(robot, 5, seed=7)
    np.testing.assert_array_equal(copy.tcp_positions(configs), robot.tcp_positions(configs))
    t = np.linspace(0.0, 1.0, 200)[:, None]
    program = 0.3 * (10 * t**3 - 15 * t**4 + 6 * t**5) * np.ones((1, 6))
    limits = pathstop.Limits([10.0] * 6, [200.0] * 6, 0.005)
    both = [
        pathstop.stop_map(program, limits, triggers=[50, 120], kinematics=robot, workers=w)
        for w in (1, 2)
    ]
    np.testing.assert_array_equal(both[0].tcp_distance, both[1].tcp_distance)
    assert np.all(both[0].tcp_distance > 0.0)
    assert isinstance(robot, pathstop.Kinematics)


def test_bad_links_and_joints_are_named():
    path = urdf_path("panda")
    with pytest.raises(pathstop.InvalidInputError, match="tip_link 'hand'.*panda_hand_tcp"):
        from_urdf(path, "hand")
    with pytest.raises(pathstop.InvalidInputError, match="base_link 'panda_leftfinger'"):
        from_urdf(path, "panda_hand_tcp", base_link="panda_leftfinger")
    with pytest.raises(pathstop.InvalidInputError, match="'finger' is not a joint"):
        from_urdf(path, "panda_hand_tcp", locked_joints={"finger": 0.0})
    with pytest.raises(
        pathstop.InvalidInputError, match=r"'panda_finger_joint1' = 0.05 is outside"
    ):
        from_urdf(path, "panda_hand_tcp", locked_joints={"panda_finger_joint1": 0.05})
    with pytest.raises(pathstop.InvalidInputError, match="no moving joint left"):
        from_urdf(path, "panda_link1", locked_joints={"panda_joint1": 0.0, **PANDA_FINGERS})


def test_a_file_that_is_not_a_urdf_is_named(tmp_path):
    other = tmp_path / "robot.urdf"
    other.write_text("<sdf version='1.6'/>")
    with pytest.raises(pathstop.InvalidInputError, match="root element <sdf>"):
        from_urdf(other, "tool0")
    with pytest.raises(pathstop.InvalidInputError, match="cannot read"):
        from_urdf(tmp_path / "missing.urdf", "tool0")


def test_builtin_robots_by_name():
    assert list(BUILTIN_ROBOTS) == ["kr16"]
    assert isinstance(builtin_robot("kr16"), pathstop.KR16)
    with pytest.raises(pathstop.InvalidInputError, match="unknown robot 'ur5'; available: kr16"):
        builtin_robot("ur5")
