"""The yaw-moment limit of the control law's feedback (``yaw_moment_limit``, both controllers).

DP engaged on a vessel already turning (exp6 with the gyro out for the first 60 s while the
environment ramps up) asked for yaw moments of 50-90 MN*m; the two azimuths give that much
only as a couple, so every reversal of the demand turned both through 180 deg and the lag
sustained a +-20 deg yaw oscillation 20-300 m off station.  The regression case is exp6
seed 4242, one of the seeds the limit was chosen on (docs/decisions.md, 2026-12-21).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from dp_core.config import ConfigError
from dp_core.lqg import LQGController, LQGParams, load_lqg
from dp_core.pid import PIDParams, load_pid
from dp_core.simulate import Scenario, simulate

ROOT = Path(__file__).resolve().parents[2]
LQG_YAML = ROOT / "config" / "controller" / "lqg.yaml"
GYRO_CASE = ROOT / "config" / "scenarios" / "faults" / "exp6_gyro_dropout.yaml"
# MSS supply vessel, origin at Lpp/2, SI (as test_lqg.py)
M = np.array([[7.2085e6, 0.0, 0.0], [0.0, 9.1791e6, -4.0591e7], [0.0, -4.0591e7, 4.0672e9]])
D = np.diag([1.2984e5, 8.2665e4, 1.8314e8])
DEG = math.pi / 180.0


@pytest.mark.parametrize("load,name", [(load_lqg, "lqg.yaml"), (load_pid, "pid.yaml")])
def test_shipped_files_set_25_mnm(load, name):
    assert load(ROOT / "config" / "controller" / name).yaw_moment_limit == pytest.approx(25e6)


@pytest.mark.parametrize("bad", [0.0, -1e6, float("nan"), float("inf")])
@pytest.mark.parametrize("cls", [LQGParams, PIDParams])
def test_bad_limits_are_refused(cls, bad):
    load = load_lqg if cls is LQGParams else load_pid
    p = load(ROOT / "config" / "controller" / ("lqg.yaml" if cls is LQGParams else "pid.yaml"))
    with pytest.raises(ValueError, match="yaw_moment_limit"):
        dataclasses.replace(p, yaw_moment_limit=bad)


def test_bad_limit_in_a_file_names_the_key(tmp_path):
    text = LQG_YAML.read_text().replace("  value: 25000.0\n  unit: kN*m", "  value: 25000.0\n  unit: kN")
    assert text != LQG_YAML.read_text()
    f = tmp_path / "lqg.yaml"
    f.write_text(text)
    (tmp_path / "estimator.yaml").write_text((LQG_YAML.parent / "estimator.yaml").read_text())
    with pytest.raises(ConfigError, match=r"lqg\.yaml: yaw_moment_limit: .*allowed units: N\*m, kN\*m"):
        load_lqg(f)


def _bare(limit: float | None, yaw_integral_time: float | None = None) -> LQGParams:
    """Shipped weights; no feed-forward, reference or command filter; first fix starts it;
    optionally a shorter yaw integral time (s) than the shipped 60 s."""
    p = load_lqg(LQG_YAML)
    est = dataclasses.replace(p.estimator, initial_fixes=1)
    Qi = p.Qi.copy()
    if yaw_integral_time is not None:
        Qi[2] *= (60.0 / yaw_integral_time) ** 2
    return dataclasses.replace(
        p,
        Qi=Qi,
        estimator=est,
        wind_feedforward=None,
        reference_omega=None,
        reference_zeta=None,
        command_filter_time=(0.0, 0.0, 0.0),
        yaw_moment_limit=limit,
    )


def test_only_the_yaw_feedback_is_limited():
    fix, head = SimpleNamespace(north=2.0, east=-1.0), SimpleNamespace(psi=4.0 * DEG)
    free = LQGController(M, D, _bare(None)).step(fix, head, np.zeros(3))
    held = LQGController(M, D, _bare(1e6)).step(fix, head, np.zeros(3))
    assert abs(free[2]) > 5e6  # 4 deg: about 20 MN*m
    np.testing.assert_array_equal(held[:2], free[:2])
    assert held[2] == pytest.approx(math.copysign(1e6, free[2]))  # no integral yet


def _yaw_step(params: LQGParams, load: float, seconds: float = 1200.0) -> tuple[float, float]:
    """Heading (rad) at the end and the moment demanded, the yaw row of M, D alone under a
    yaw load step ``load`` (N*m), explicit Euler at the control period."""
    ctl = LQGController(M, D, params)
    psi, r, tau = 0.0, 0.0, np.zeros(3)
    for _ in range(round(seconds / params.dt)):
        tau = ctl.step(SimpleNamespace(north=0.0, east=0.0), SimpleNamespace(psi=psi), np.zeros(3))
        r += params.dt * (tau[2] + load - D[2, 2] * r) / M[2, 2]
        psi += params.dt * r
    return psi, float(tau[2])


@pytest.mark.parametrize("yaw_integral_time", [None, 15.0])
def test_the_integral_is_not_limited(yaw_integral_time):
    """A yaw load step beyond the limit is still held: the integral takes all of it."""
    psi, N = _yaw_step(_bare(25e6, yaw_integral_time), 30e6)
    assert abs(psi) < 0.05 * DEG
    assert N == pytest.approx(-30e6, rel=1e-3)


def test_the_integral_does_not_wind_up_against_the_cut_feedback(monkeypatch):
    """With a fast yaw integral (15 s) the integral, integrating the large heading error
    while the braking feedback is cut, would overrule it and run the heading round."""
    psi, _ = _yaw_step(_bare(25e6, 15.0), 20e6)
    assert abs(psi) < 0.05 * DEG
    monkeypatch.setattr(LQGController, "_hold_against_cut", lambda self, dz: dz)
    psi, _ = _yaw_step(_bare(25e6, 15.0), 20e6)
    assert abs(psi) > math.pi  # without the hold


def _gyro_late(limit: float | None) -> tuple[float, float]:
    sc = Scenario.load(GYRO_CASE)
    f = dataclasses.replace(sc.faults[0], start=0.0, duration=60.0)
    sc = dataclasses.replace(sc, seed=4242, faults=(f,), duration=480.0)
    cp = dataclasses.replace(load_lqg(LQG_YAML), yaw_moment_limit=limit)
    r = simulate(sc, controller_params=cp)
    e, late = r.error_ned, r.t >= 360.0
    return float(np.hypot(e[late, 0], e[late, 1]).max()), float(np.degrees(np.abs(e[late, 2])).max())


def test_dp_engaged_on_a_turning_vessel_settles_instead_of_limit_cycling():
    held_m, held_deg = _gyro_late(25e6)
    free_m, free_deg = _gyro_late(None)
    print(f"\nwith the limit: {held_m:.1f} m {held_deg:.1f} deg; without: {free_m:.1f} m {free_deg:.1f} deg")
    assert held_m < 10.0 and held_deg < 5.0
    assert free_deg > 15.0  # the yaw oscillation
