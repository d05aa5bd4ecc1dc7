"""KR 16-2 kinematics: FK checked two independent ways, Jacobian, closed-form IK round trips."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import pathstop
from pathstop.kinematics import KR16, Kinematics, load_kr16_data, tcp_deviation

SHARED_DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "kuka_kr16_2.json"


@pytest.fixture(scope="module")
def robot():
    return KR16()


def random_configurations(robot, count, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper, size=(count, 6))


def dh_pose(q, rows):
    """Standard DH, Rz(theta) Tz(d) Tx(a) Rx(alpha), theta = sign*q + offset (data file)."""
    pose = np.eye(4)
    for value, (a, alpha, d, sign, offset) in zip(q, rows):
        theta = sign * value + offset
        ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        pose = pose @ np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0.0, sa, ca, d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
    return pose


def test_bundled_data_is_the_shared_data_file():
    if not SHARED_DATA.exists():
        pytest.skip("../shared/data/kuka_kr16_2.json is not beside this checkout")
    assert load_kr16_data() == json.loads(SHARED_DATA.read_text())


def test_forward_kinematics_matches_the_equivalent_dh_table(robot):
    rows = load_kr16_data()["equivalent_standard_dh"]["rows_a_alpha_d_sign_offset"]
    q = random_configurations(robot, 200, seed=1)
    poses = robot.fk(q)
    for config, pose in zip(q, poses):
        np.testing.assert_allclose(pose, dh_pose(config, rows), atol=1e-12)


def test_home_pose_of_the_data_file(robot):
    pose = robot.fk(robot.home_q)
    # home_q_deg is given to 0.01 deg, about 1.7e-4 m at 1 m reach
    np.testing.assert_allclose(pose[:3, 3], robot.home_tcp, atol=1e-4)
    np.testing.assert_allclose(pose[:3, :3], robot.tool_orientation, atol=1e-3)


def test_batched_and_single_forward_kinematics_agree(robot):
    q = random_configurations(robot, 5, seed=2)
    batched = robot.fk(q)
    for config, pose in zip(q, batched):
        np.testing.assert_array_equal(robot.fk(config), pose)
    np.testing.assert_array_equal(robot.tcp_positions(q), batched[:, :3, 3])


def rotation_log(rotation):
    angle = math.acos(max(-1.0, min(1.0, 0.5 * (np.trace(rotation) - 1.0))))
    if angle < 1e-12:
        return np.zeros(3)
    skew = (rotation - rotation.T) / (2.0 * math.sin(angle))
    return angle * np.array([skew[2, 1], skew[0, 2], skew[1, 0]])


def test_geometric_jacobian_matches_finite_differences(robot):
    h = 1e-6
    for config in random_configurations(robot, 20, seed=3):
        jac = robot.jacobian(config)
        numeric = np.empty((6, 6))
        for i in range(6):
            step = np.zeros(6)
            step[i] = h
            plus, minus = robot.fk(config + step), robot.fk(config - step)
            numeric[:3, i] = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
            numeric[3:, i] = rotation_log(plus[:3, :3] @ minus[:3, :3].T) / (2 * h)
        np.testing.assert_allclose(jac, numeric, atol=1e-8)


def test_batched_jacobian_agrees_with_single(robot):
    q = random_configurations(robot, 4, seed=4)
    batched = robot.jacobian(q)
    for config, jac in zip(q, batched):
        np.testing.assert_array_equal(robot.jacobian(config), jac)


def test_pinocchio_cross_check(robot):
    pin = pytest.importorskip("pinocchio")
    model = pin.Model()
    parent = 0
    for joint in robot.joints:
        placement = pin.SE3(np.eye(3), joint.origin)
        parent = model.addJoint(
            parent, pin.JointModelRevoluteUnaligned(joint.axis), placement, joint.name
        )
        model.appendBodyToJoint(parent, pin.Inertia.Random(), pin.SE3.Identity())
    tool = np.eye(3)
    tool[:, :] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]  # RotY(+pi/2)
    frame = model.addFrame(
        pin.Frame("tool0", parent, 0, pin.SE3(tool, robot.flange), pin.FrameType.OP_FRAME)
    )
    data = model.createData()
    for config in random_configurations(robot, 50, seed=5):
        pin.forwardKinematics(model, data, config)
        pin.updateFramePlacements(model, data)
        np.testing.assert_allclose(data.oMf[frame].homogeneous, robot.fk(config), atol=1e-12)
        jac = pin.computeFrameJacobian(model, data, config, frame, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(jac, robot.jacobian(config), atol=1e-12)


def test_ik_recovers_every_configuration_and_round_trips(robot):
    for config in random_configurations(robot, 300, seed=6):
        pose = robot.fk(config)
        solutions = robot.ik_solutions(pose[:3, 3], pose[:3, :3])
        assert solutions.shape[0] >= 1
        positions = robot.fk(solutions)[:, :3, 3]
        assert np.abs(positions - pose[:3, 3]).max() <= 1e-9
        np.testing.assert_allclose(
            robot.fk(solutions)[:, :3, :3],
            np.broadcast_to(pose[:3, :3], (solutions.shape[0], 3, 3)),
            atol=1e-9,
        )
        wrapped = np.abs((solutions - config + math.pi) % (2 * math.pi) - math.pi)
        assert wrapped.max(axis=1).min() < 1e-7


def test_ik_path_round_trip_and_continuity(robot):
    # a circle of 0.2 m radius in the plane x = 1.0 around the home TCP, tool pointing down
    angle = np.linspace(0.0, 2 * math.pi, 721)
    points = np.stack(
        [np.full_like(angle, 1.0), 0.2 * np.sin(angle), 0.8 + 0.2 * np.cos(angle)], axis=1
    )
    q = robot.ik_path(points)
    assert np.abs(robot.tcp_positions(q) - points).max() <= 1e-9
    np.testing.assert_allclose(
        robot.fk(q)[:, :3, :3],
        np.broadcast_to(robot.tool_orientation, (q.shape[0], 3, 3)),
        atol=1e-12,
    )
    assert np.abs(np.diff(q, axis=0)).max() < 0.02  # one branch: no jump between samples
    assert np.all(q >= robot.lower) and np.all(q <= robot.upper)


def test_ik_picks_the_solution_nearest_to_the_reference(robot):
    pose = robot.fk(robot.home_q)
    np.testing.assert_allclose(robot.ik(pose[:3, 3], pose[:3, :3]), robot.home_q, atol=1e-12)


def test_ik_out_of_reach_names_the_row(robot):
    points = np.array([[1.0, 0.0, 0.8], [3.0, 0.0, 0.8]])
    with pytest.raises(pathstop.InvalidInputError, match="positions row 1"):
        robot.ik_path(points)


def test_bad_orientation_is_rejected(robot):
    with pytest.raises(pathstop.InvalidInputError, match="orientation"):
        robot.ik([1.0, 0.0, 0.8], np.diag([1.0, 1.0, 2.0]))


def test_limits_are_the_data_file_default_set(robot):
    limits = robot.limits()
    data = load_kr16_data()["acceleration_and_jerk"]
    np.testing.assert_array_equal(limits.max_acceleration, data["max_acceleration"])
    np.testing.assert_array_equal(limits.max_jerk, data["max_jerk"])
    assert limits.cycle_time == 0.004


def test_kinematics_interface_works_for_any_robot():
    class PlanarTwoLink(Kinematics):
        def tcp_positions(self, q):
            q = np.asarray(q, dtype=float)
            x = np.cos(q[:, 0]) + np.cos(q[:, 0] + q[:, 1])
            y = np.sin(q[:, 0]) + np.sin(q[:, 0] + q[:, 1])
            return np.stack([x, y, np.zeros_like(x)], axis=1)

    robot = PlanarTwoLink()
    # desired: q2 = 0, q1 from 0 to 1 rad: the TCP runs on an arc of radius 2
    desired = np.stack([np.linspace(0.0, 1.0, 11), np.zeros(11)], axis=1)
    # command with q2 = 0.2: TCP at radius r = 2 cos(0.1), angle 0.6 (a desired vertex). The
    # nearest point is on a neighbouring chord, whose line lies 2 cos(0.05) from the origin
    # with its normal 0.05 rad from the command: distance cos(0.05) (2 - r).
    command = np.array([[0.5, 0.2]])
    distance = tcp_deviation(robot, command, desired)
    expected = math.cos(0.05) * (2.0 - 2.0 * math.cos(0.1))
    np.testing.assert_allclose(distance, [expected], rtol=1e-9)


def test_kinematics_is_a_protocol_any_object_with_tcp_positions_satisfies():
    class Duck:
        def tcp_positions(self, q):
            return np.zeros((len(q), 3))

    assert isinstance(Duck(), Kinematics)
    assert isinstance(KR16(), Kinematics)
    assert not isinstance(object(), Kinematics)
    with pytest.raises(TypeError):
        Kinematics()
    with pytest.raises(pathstop.InvalidInputError, match="tcp_positions"):
        tcp_deviation(object(), np.zeros((1, 6)), np.zeros((2, 6)))  # type: ignore[arg-type]


def test_joint_names_and_velocity_limits_are_the_data_files(robot):
    joints = load_kr16_data()["joints"]
    assert robot.joint_names == tuple(j["name"] for j in joints)
    np.testing.assert_array_equal(robot.max_velocity, [j["max_velocity"] for j in joints])
    np.testing.assert_array_equal(robot.lower, [j["lower"] for j in joints])
    np.testing.assert_array_equal(robot.upper, [j["upper"] for j in joints])


def test_malformed_robot_data_is_rejected():
    data = load_kr16_data()
    del data["flange_xyz"]
    with pytest.raises(pathstop.InvalidInputError, match="flange_xyz"):
        KR16(data)
    data = load_kr16_data()
    data["joints"][1]["axis"] = [0, 2, 0]
    with pytest.raises(pathstop.InvalidInputError, match="joint A2"):
        KR16(data)


def test_robot_arrays_are_read_only(robot):
    with pytest.raises(ValueError):
        robot.home_q[0] = 1.0
