"""Frame conventions, message builders and validators of dp_interfaces.

NED/FRD inside, ENU/FLU (REP-103/105) on the wire.  The sign tests do not
compare against the same formulas the code uses: they check physical
consistency (kinematics, lever arms, thrust directions) in both frames.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from dp_core import frames as core_frames
from dp_core.frames import (
    angle_from_flu,
    angle_to_flu,
    cov_eta_from_enu,
    cov_eta_to_enu,
    eta_from_enu,
    eta_to_enu,
    nu_from_flu,
    nu_to_flu,
    quaternion_to_yaw,
    tau_from_flu,
    tau_to_flu,
    wrap_angle,
    yaw_enu_to_ned,
    yaw_ned_to_enu,
    yaw_to_quaternion,
)
from dp_interfaces import frames, validate
from dp_interfaces.frames import THRUSTER_NAMES, UNUSED_VARIANCE

RNG = np.random.default_rng(20240611)
N = 200


def random_eta(n: int = N) -> np.ndarray:
    return np.column_stack(
        [RNG.uniform(-500, 500, n), RNG.uniform(-500, 500, n), RNG.uniform(-math.pi, math.pi, n)]
    )


def random_body(n: int = N) -> np.ndarray:
    return RNG.normal(0.0, 3.0, (n, 3))


def rot2(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


# -- angles ------------------------------------------------------------------------


def test_wrap_angle_range_and_edges() -> None:
    a = RNG.uniform(-50, 50, 1000)
    w = wrap_angle(a)
    assert np.all(w > -math.pi) and np.all(w <= math.pi)
    # same direction: difference is a multiple of 2 pi
    k = (a - w) / (2 * math.pi)
    np.testing.assert_allclose(k, np.round(k), atol=1e-9)
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi)
    assert isinstance(wrap_angle(0.5), float)


def test_yaw_conversion_known_headings() -> None:
    # north (psi 0) is ENU yaw pi/2; east (psi pi/2) is yaw 0; west is yaw pi.
    assert yaw_ned_to_enu(0.0) == pytest.approx(math.pi / 2)
    assert yaw_ned_to_enu(math.pi / 2) == pytest.approx(0.0)
    assert yaw_ned_to_enu(-math.pi / 2) == pytest.approx(math.pi)
    psi = RNG.uniform(-math.pi, math.pi, N)
    np.testing.assert_allclose(wrap_angle(yaw_enu_to_ned(yaw_ned_to_enu(psi)) - psi), 0.0, atol=1e-12)


def test_quaternion_round_trip_and_known_value() -> None:
    for yaw in RNG.uniform(-math.pi, math.pi, N):
        q = yaw_to_quaternion(yaw)
        assert math.fsum(c * c for c in q) == pytest.approx(1.0)
        assert quaternion_to_yaw(*q) == pytest.approx(yaw, abs=1e-12)
    x, y, z, w = yaw_to_quaternion(math.pi / 2)
    assert (x, y) == (0.0, 0.0)
    assert z == pytest.approx(math.sqrt(0.5)) and w == pytest.approx(math.sqrt(0.5))


def test_quaternion_to_yaw_ignores_roll_and_pitch() -> None:
    # q = qz(yaw) * qy(pitch) * qx(roll), Hamilton product written out (z-y-x Euler).
    def qmul(a, b):
        ax, ay, az, aw = a
        bx, by, bz, bw = b
        return (
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        )

    for yaw, pitch, roll in zip(
        RNG.uniform(-3, 3, 50), RNG.uniform(-0.3, 0.3, 50), RNG.uniform(-0.3, 0.3, 50)
    ):
        qy = (0.0, math.sin(pitch / 2), 0.0, math.cos(pitch / 2))
        qx = (math.sin(roll / 2), 0.0, 0.0, math.cos(roll / 2))
        q = qmul(yaw_to_quaternion(yaw), qmul(qy, qx))
        assert quaternion_to_yaw(*q) == pytest.approx(yaw, abs=1e-9)


# -- poses, velocities, wrenches --------------------------------------------------------


def test_known_pose_heading_east() -> None:
    # Vessel 10 m north, 20 m east of the origin, bow pointing east.
    x, y, yaw = eta_to_enu([10.0, 20.0, math.pi / 2])
    assert (x, y) == (20.0, 10.0)
    assert yaw == pytest.approx(0.0, abs=1e-15)


def test_pose_round_trip() -> None:
    for eta in random_eta():
        back = eta_from_enu(eta_to_enu(eta))
        np.testing.assert_allclose(back[:2], eta[:2])
        assert wrap_angle(back[2] - eta[2]) == pytest.approx(0.0, abs=1e-12)


def test_body_round_trips() -> None:
    for b in random_body():
        np.testing.assert_allclose(nu_from_flu(nu_to_flu(b)), b)
        np.testing.assert_allclose(tau_from_flu(tau_to_flu(b)), b)


def test_sway_to_starboard_is_negative_flu() -> None:
    u, v, r = nu_to_flu([1.0, 0.5, 0.02])
    assert u == 1.0 and v < 0 and r < 0


def test_kinematics_agree_in_both_frames() -> None:
    """eta_dot = R(psi) nu (thesis eq. 1-2) in NED equals R(yaw) nu_flu in ENU."""
    for eta, nu in zip(random_eta(50), random_body(50)):
        n_dot, e_dot = rot2(eta[2]) @ nu[:2]  # NED: north, east rates
        yaw = eta_to_enu(eta)[2]
        u, v_flu, r_flu = nu_to_flu(nu)
        x_dot, y_dot = rot2(yaw) @ np.array([u, v_flu])
        assert x_dot == pytest.approx(e_dot) and y_dot == pytest.approx(n_dot)
        # yaw rate: advance psi by r dt, the ENU yaw must advance by r_flu dt
        dt = 1e-6
        yaw2 = eta_to_enu([eta[0], eta[1], eta[2] + nu[2] * dt])[2]
        assert wrap_angle(yaw2 - yaw) / dt == pytest.approx(r_flu, rel=1e-5, abs=1e-6)


def test_wrench_lever_arm_consistent() -> None:
    """A side force Y at x = l gives N = l Y in FRD, and the same relation holds in FLU."""
    for lever, side in zip(RNG.uniform(-40, 40, 20), RNG.uniform(-1e5, 1e5, 20)):
        fx, fy, mz = tau_to_flu([0.0, side, lever * side])
        assert fx == 0.0
        assert fy == pytest.approx(-side)
        assert mz == pytest.approx(lever * fy)


@pytest.mark.parametrize("angle_frd", [0.3, math.pi / 2, -2.0, math.pi])
def test_thruster_angle_gives_the_same_force(angle_frd: float) -> None:
    thrust = 1.0e5
    tau_frd = [thrust * math.cos(angle_frd), thrust * math.sin(angle_frd), 0.0]
    a = angle_to_flu(angle_frd)
    force_flu = [thrust * math.cos(a), thrust * math.sin(a)]
    np.testing.assert_allclose(force_flu, tau_to_flu(tau_frd)[:2], atol=1e-6)
    assert wrap_angle(angle_from_flu(a) - angle_frd) == pytest.approx(0.0, abs=1e-12)


def test_thruster_to_starboard_is_negative_flu_angle() -> None:
    assert angle_to_flu(math.pi / 2) == pytest.approx(-math.pi / 2)


def test_covariance_rotation() -> None:
    p = np.array([[1.0, 0.5, 0.05], [0.5, 4.0, 0.1], [0.05, 0.1, 0.01]])  # north, east, psi
    q = cov_eta_to_enu(p)
    assert q[0, 0] == 4.0 and q[1, 1] == 1.0 and q[2, 2] == 0.01
    assert q[0, 1] == 0.5
    assert q[0, 2] == pytest.approx(-0.1) and q[1, 2] == pytest.approx(-0.05)
    np.testing.assert_allclose(cov_eta_from_enu(q), p)
    # the ENU covariance is that of the linearly mapped samples
    samples = RNG.multivariate_normal(np.zeros(3), p, 20000)
    mapped = np.array([[s[1], s[0], -s[2]] for s in samples])
    np.testing.assert_allclose(np.cov(mapped.T), q, atol=0.15)


def test_shape_errors() -> None:
    with pytest.raises(ValueError, match="shape"):
        eta_to_enu([1.0, 2.0])
    with pytest.raises(ValueError, match="shape"):
        tau_to_flu(np.zeros((3, 1)))
    with pytest.raises(ValueError, match="shape"):
        cov_eta_to_enu(np.eye(2))


def test_stamp_round_trip() -> None:
    assert frames.sec_to_stamp(1.5) == (1, 500_000_000)
    assert frames.sec_to_stamp(-0.25) == (-1, 750_000_000)
    for t in RNG.uniform(0, 1e6, 100):
        sec, ns = frames.sec_to_stamp(t)
        assert frames.stamp_to_sec(SimpleNamespace(sec=sec, nanosec=ns)) == pytest.approx(t, abs=1e-9)
    with pytest.raises(ValueError):
        frames.sec_to_stamp(math.nan)


# -- duck-typed readers/writers on plain objects (as rosbags gives them) --------------------


def ns_odometry() -> SimpleNamespace:
    vec = lambda: SimpleNamespace(x=0.0, y=0.0, z=0.0)  # noqa: E731
    pose = SimpleNamespace(position=vec(), orientation=SimpleNamespace(x=0.0, y=0.0, z=0.0, w=1.0))
    twist = SimpleNamespace(linear=vec(), angular=vec())
    return SimpleNamespace(pose=SimpleNamespace(pose=pose), twist=SimpleNamespace(twist=twist))


def test_odometry_round_trip_on_plain_objects() -> None:
    for eta, nu in zip(random_eta(30), random_body(30)):
        msg = frames.fill_odometry(ns_odometry(), eta, nu)
        assert msg.pose.pose.position.x == pytest.approx(eta[1])  # x = east
        e2, n2 = frames.eta_nu_from_odometry(msg)
        np.testing.assert_allclose(e2[:2], eta[:2])
        assert wrap_angle(e2[2] - eta[2]) == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(n2, nu)


def test_wrench_and_pose_unwrap_stamped() -> None:
    vec = lambda: SimpleNamespace(x=0.0, y=0.0, z=0.0)  # noqa: E731
    stamped = SimpleNamespace(header=None, wrench=SimpleNamespace(force=vec(), torque=vec()))
    frames.fill_wrench(stamped, [1.0, 2.0, 3.0])
    assert (stamped.wrench.force.y, stamped.wrench.torque.z) == (-2.0, -3.0)
    np.testing.assert_allclose(frames.tau_from_wrench(stamped), [1.0, 2.0, 3.0])
    pose_stamped = SimpleNamespace(pose=ns_odometry().pose.pose)
    frames.fill_pose(pose_stamped, [5.0, -7.0, 0.4])
    np.testing.assert_allclose(frames.eta_from_pose(pose_stamped), [5.0, -7.0, 0.4])
    with pytest.raises(ValueError, match="no field"):
        frames.eta_from_pose(SimpleNamespace(foo=1))


def test_joint_state_reorders_and_converts() -> None:
    js = SimpleNamespace(
        name=["azimuth_fwd", "azimuth_aft"], position=[0.5, -1.0], velocity=[], effort=[2e5, 1e5]
    )
    angle, thrust = frames.thrusters_from_joint_state(js)
    np.testing.assert_allclose(angle, [1.0, -0.5])  # FRD = -FLU, in THRUSTER_NAMES order
    np.testing.assert_allclose(thrust, [1e5, 2e5])
    out = frames.fill_joint_state(SimpleNamespace(), THRUSTER_NAMES, angle, thrust)
    assert out.name == list(THRUSTER_NAMES) and out.position == pytest.approx([-1.0, 0.5])
    with pytest.raises(ValueError, match="lacks"):
        frames.thrusters_from_joint_state(SimpleNamespace(name=["a"], position=[0.0], effort=[0.0]))
    with pytest.raises(ValueError, match="one angle"):
        frames.fill_joint_state(SimpleNamespace(), THRUSTER_NAMES, [0.0], [0.0, 1.0])


# -- rclpy message builders (dp_interfaces.convert) ---------------------------------------


def test_odometry_msg_frames_and_covariance() -> None:
    from dp_interfaces import convert

    eta, nu = np.array([10.0, 20.0, math.pi / 2]), np.array([1.0, 0.5, 0.01])
    p = np.diag([1.0, 4.0, 0.01])
    msg = convert.odometry_msg(eta, nu, 12.25, pose_cov=p)
    assert (msg.header.frame_id, msg.child_frame_id) == ("map", "base_link")
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 250_000_000)
    assert (msg.pose.pose.position.x, msg.pose.pose.position.y) == (20.0, 10.0)
    assert msg.twist.twist.linear.y == -0.5 and msg.twist.twist.angular.z == -0.01
    cov = np.asarray(msg.pose.covariance).reshape(6, 6)
    assert cov[0, 0] == 4.0 and cov[1, 1] == 1.0 and cov[5, 5] == 0.01
    assert cov[2, 2] == cov[3, 3] == cov[4, 4] == UNUSED_VARIANCE
    assert not np.any(np.asarray(msg.twist.covariance))  # no twist_cov: unknown (zeros)
    e2, n2 = convert.parse_odometry(msg)
    np.testing.assert_allclose(e2, eta, atol=1e-12)
    np.testing.assert_allclose(n2, nu)
    assert validate.validate_odometry(msg) is None


def test_navsatfix_msg_degrees_and_enu_covariance() -> None:
    from sensor_msgs.msg import NavSatFix, NavSatStatus

    from dp_interfaces import convert

    lat, lon = math.radians(58.0001), math.radians(2.0002)
    msg = convert.navsatfix_msg(lat, lon, 0.0, sigma_north=3.0, sigma_east=2.0, stamp=5.0)
    assert msg.latitude == pytest.approx(58.0001) and msg.longitude == pytest.approx(2.0002)
    cov = np.asarray(msg.position_covariance)
    assert cov[0] == 4.0 and cov[4] == 9.0 and cov[8] == UNUSED_VARIANCE  # ENU: east first
    assert msg.position_covariance_type == NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
    assert msg.status.status == NavSatStatus.STATUS_FIX and msg.header.frame_id == "gps_link"
    lat2, lon2, _alt, sn, se = convert.parse_navsatfix(msg)
    assert (lat2, lon2, sn, se) == (pytest.approx(lat), pytest.approx(lon), 3.0, 2.0)
    assert validate.validate_navsatfix(msg, "gps_link") is None
    with pytest.raises(ValueError, match="sigma_north"):
        convert.navsatfix_msg(lat, lon, 0.0, -1.0, 1.0, 0.0)


def test_imu_msg_heading_and_unknown_fields() -> None:
    from dp_interfaces import convert

    sigma = math.radians(2.0)
    msg = convert.imu_msg(math.pi / 2, sigma, 3.0)  # heading east
    assert quaternion_to_yaw(msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w) == (
        pytest.approx(0.0, abs=1e-12)
    )
    oc = np.asarray(msg.orientation_covariance)
    assert oc[8] == pytest.approx(sigma**2) and oc[0] == oc[4] == UNUSED_VARIANCE
    assert msg.angular_velocity_covariance[0] == -1.0
    assert msg.linear_acceleration_covariance[0] == -1.0
    psi, s = convert.parse_imu(msg)
    assert psi == pytest.approx(math.pi / 2) and s == pytest.approx(sigma)
    assert validate.validate_imu(msg, "imu_link") is None
    assert convert.parse_imu_rate(msg) is None  # no rate of turn


def test_imu_msg_rate_of_turn_sign_and_bad_values() -> None:
    from dp_interfaces import convert

    s_rate = math.radians(0.1)
    msg = convert.imu_msg(0.0, 0.03, 3.0, rate_ned=0.02, sigma_rate=s_rate)  # turning to starboard
    assert msg.angular_velocity.z == pytest.approx(-0.02)  # FLU: z up, clockwise is negative
    ac = np.asarray(msg.angular_velocity_covariance)
    assert ac[8] == pytest.approx(s_rate**2) and ac[0] == ac[4] == UNUSED_VARIANCE
    assert convert.parse_imu_rate(msg) == pytest.approx(0.02)
    assert validate.validate_imu(msg, "imu_link") is None
    msg.angular_velocity.z = math.nan
    assert "angular_velocity" in validate.validate_imu(msg, "imu_link")
    msg.angular_velocity.z = 0.0
    msg.angular_velocity_covariance[8] = math.inf
    assert "angular velocity covariance" in validate.validate_imu(msg, "imu_link")
    with pytest.raises(ValueError, match="rate_ned"):
        convert.imu_msg(0.0, 0.03, 3.0, rate_ned=math.nan, sigma_rate=s_rate)
    with pytest.raises(ValueError, match="sigma_rate"):
        convert.imu_msg(0.0, 0.03, 3.0, rate_ned=0.01)


def test_wrench_joint_state_pose_msgs() -> None:
    from dp_interfaces import convert

    w = convert.wrench_msg([1e5, 2e4, -3e6], 1.0)
    assert w.header.frame_id == "base_link" and w.wrench.force.y == -2e4 and w.wrench.torque.z == 3e6
    np.testing.assert_allclose(convert.parse_wrench(w), [1e5, 2e4, -3e6])
    js = convert.joint_state_msg(THRUSTER_NAMES, [0.2, -0.4], [1e5, 5e4], 1.0)
    assert list(js.position) == pytest.approx([-0.2, 0.4])
    a, t = convert.parse_joint_state(js)
    np.testing.assert_allclose(a, [0.2, -0.4])
    np.testing.assert_allclose(t, [1e5, 5e4])
    assert validate.validate_joint_state(js) is None
    ps = convert.pose_msg([3.0, 4.0, -1.0], 0.0)
    np.testing.assert_allclose(convert.parse_pose(ps), [3.0, 4.0, -1.0])
    assert validate.validate_pose(ps) is None
    with pytest.raises(TypeError):
        convert.time_msg("now")


# -- validators ------------------------------------------------------------------------


def good_odometry():
    from dp_interfaces import convert

    return convert.odometry_msg([1.0, 2.0, 0.3], [0.1, 0.0, 0.0], 1.0)


@pytest.mark.parametrize(
    ("corrupt", "reason"),
    [
        (lambda m: setattr(m.pose.pose.position, "x", math.nan), "non-finite pose"),
        (lambda m: setattr(m.twist.twist.angular, "z", math.inf), "non-finite twist"),
        (lambda m: setattr(m.header, "frame_id", "odom"), "frame 'odom' != 'map'"),
        (lambda m: setattr(m, "child_frame_id", "imu_link"), "child frame"),
        (lambda m: setattr(m.pose.pose.orientation, "w", 0.0), "not a unit quaternion"),
        (lambda m: m.pose.covariance.__setitem__(0, -1.0), "negative variance"),
        (lambda m: m.pose.covariance.__setitem__(1, 0.7), "not symmetric"),
    ],
)
def test_validate_odometry_catches(corrupt, reason: str) -> None:
    msg = good_odometry()
    assert validate.validate_odometry(msg) is None
    corrupt(msg)
    got = validate.validate_odometry(msg)
    assert got is not None and reason in got


def test_validators_never_raise_on_garbage() -> None:
    for fn in (
        validate.validate_odometry,
        validate.validate_wrench,
        validate.validate_pose,
        validate.validate_navsatfix,
        validate.validate_imu,
        validate.validate_joint_state,
    ):
        for garbage in (None, 42, "x", SimpleNamespace(), SimpleNamespace(header=SimpleNamespace())):
            reason = fn(garbage)
            assert isinstance(reason, str) and reason.startswith("malformed")


def test_validate_joint_state_names_and_sizes() -> None:
    def js(name, position, effort, velocity=()):
        return SimpleNamespace(
            name=list(name), position=list(position), velocity=list(velocity), effort=list(effort)
        )

    ok = js(THRUSTER_NAMES, [0.0, 0.1], [1.0, 2.0])
    assert validate.validate_joint_state(ok) is None
    assert "unknown joint 'bow_tunnel'" in validate.validate_joint_state(
        js(["azimuth_aft", "bow_tunnel"], [0, 0], [0, 0])
    )
    assert "missing joint 'azimuth_fwd'" in validate.validate_joint_state(js(["azimuth_aft"], [0], [0]))
    assert "duplicate" in validate.validate_joint_state(js(["azimuth_aft"] * 2, [0, 0], [0, 0]))
    assert "1 position values for 2 joints" in validate.validate_joint_state(
        js(THRUSTER_NAMES, [0.0], [1, 2])
    )
    assert "non-finite effort" in validate.validate_joint_state(js(THRUSTER_NAMES, [0, 0], [1.0, math.nan]))
    assert "velocity" in validate.validate_joint_state(js(THRUSTER_NAMES, [0, 0], [1, 2], velocity=[0.0]))


def test_validate_wrench_navsatfix_imu() -> None:
    from sensor_msgs.msg import NavSatStatus

    from dp_interfaces import convert

    w = convert.wrench_msg([1.0, 2.0, 3.0], 0.0)
    w.wrench.force.x = math.nan
    assert validate.validate_wrench(w) == "non-finite wrench"
    w2 = convert.wrench_msg([1.0, 2.0, 3.0], 0.0, frame_id="map")
    assert "frame 'map' != 'base_link'" in validate.validate_wrench(w2)
    fix = convert.navsatfix_msg(0.1, 0.2, 0.0, 1.0, 1.0, 0.0)
    fix.status.status = NavSatStatus.STATUS_NO_FIX
    assert validate.validate_navsatfix(fix) == "no fix"
    fix = convert.navsatfix_msg(0.1, 0.2, 0.0, 1.0, 1.0, 0.0)
    fix.latitude = 95.0
    assert "out of range" in validate.validate_navsatfix(fix)
    imu = convert.imu_msg(0.0, 0.01, 0.0)
    imu.orientation_covariance[0] = -1.0
    assert "orientation unknown" in validate.validate_imu(imu)


def test_frames_and_validate_import_no_rclpy() -> None:
    """dp_core's bag analysis imports these without ROS: they must not pull rclpy in."""
    import os
    import subprocess
    import sys

    code = "import sys, dp_interfaces.frames, dp_interfaces.validate; sys.exit('rclpy' in sys.modules)"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    assert subprocess.run([sys.executable, "-c", code], env=env, check=False).returncode == 0


@pytest.mark.parametrize(
    ("speed", "angle_deg", "flu"),
    [
        (10.0, 0.0, (-10.0, 0.0)),  # head wind: the air moves aft
        (10.0, 90.0, (0.0, -10.0)),  # from port: the air moves to starboard (FLU y < 0)
        (10.0, -90.0, (0.0, 10.0)),  # from starboard: to port
        (10.0, 180.0, (10.0, 0.0)),  # from astern: forward
    ],
)
def test_apparent_wind_signs_and_round_trip(speed, angle_deg, flu):
    x, y = core_frames.apparent_wind_to_flu(speed, math.radians(angle_deg))
    assert (x, y) == pytest.approx(flu, abs=1e-12)
    s, a = core_frames.apparent_wind_from_flu(x, y)
    assert s == pytest.approx(speed)
    assert core_frames.wrap_angle(a - math.radians(angle_deg)) == pytest.approx(0.0, abs=1e-12)


def test_air_velocity_ned_enu_round_trip():
    x, y = core_frames.air_velocity_to_enu([3.0, -4.0])  # 3 m/s north, 4 m/s west
    assert (x, y) == (-4.0, 3.0)
    np.testing.assert_array_equal(core_frames.air_velocity_from_enu(x, y), [3.0, -4.0])


def test_validate_vector3():
    def msg(x, frame="map", sec=5):
        return SimpleNamespace(
            header=SimpleNamespace(frame_id=frame, stamp=SimpleNamespace(sec=sec, nanosec=0)),
            vector=SimpleNamespace(x=x, y=0.0, z=0.0),
        )

    assert validate.validate_vector3(msg(1.0), "map") is None
    assert "frame" in validate.validate_vector3(msg(1.0, "odom"), "map")
    assert "finite" in validate.validate_vector3(msg(math.nan), "map")
    assert validate.validate_vector3(msg(1.0, "anything"), None) is None
