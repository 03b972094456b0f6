"""The graph runner's command line: bad scenario files, durations, rtf, namespaces and ports are
one line and exit 2 (nothing started); the user's ROS_DOMAIN_ID."""

from __future__ import annotations

from pathlib import Path

import pytest

from dp_vessel_sim import graph

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    ("content", "reason"),
    [
        (b"\xff\xfe\x00binary", "not a UTF-8 text file"),
        (b"scenario: [1, 2", "invalid YAML"),
        (b"- just a list\n", "top level must be a mapping"),
        (None, "cannot read file"),
    ],
)
def test_bad_scenario_file_one_line_exit_2(tmp_path, capsys, content, reason):
    path = tmp_path / "scenario.yaml"
    if content is not None:
        path.write_bytes(content)
    assert graph.main([str(path), "--duration", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and reason in err[0] and "Traceback" not in err[0], err


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--duration", "-5"], "--duration: duration must be finite and at least 10 time steps"),
        (["--duration", "inf"], "--duration: duration must be finite"),
        (["--rtf", "0"], "--rtf: must be in [0.01, 1000], got 0"),
        (["--rtf", "nan"], "--rtf: must be in [0.01, 1000], got nan"),
        (
            ["--namespace", "1bad"],
            "--namespace: '1bad' is not a ROS namespace: namespace must not have a token",
        ),
        (["--namespace", "a-b"], "--namespace: 'a-b' is not a ROS namespace"),
        (["--foxglove", "70000"], "--foxglove: a port in 0..65535, got 70000"),
    ],
)
def test_bad_arguments_one_line_exit_2(tmp_path, capsys, args, expected):
    scenario = REPO / "config" / "scenarios" / "exp2_nonlinear_offset.yaml"
    out = tmp_path / "run"
    assert graph.main([str(scenario), "--out", str(out), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0], err
    assert not out.exists()


def test_unwritable_out_one_line_exit_2_no_node_started(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(graph, "run_graph", lambda *a, **k: pytest.fail("started before --out was checked"))
    scenario = REPO / "config" / "scenarios" / "exp2_nonlinear_offset.yaml"
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert graph.main([str(scenario), "--out", str(blocker / "run"), "--duration", "10"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: --out {blocker / 'run'}: cannot create the folder (Not a directory)"], err


def test_users_ros_domain_id_is_honoured(monkeypatch, capsys):
    monkeypatch.setenv("ROS_DOMAIN_ID", "42")
    assert graph._domain_from_env() == 42
    monkeypatch.delenv("ROS_DOMAIN_ID")
    assert graph._domain_from_env() is None
    monkeypatch.setenv("ROS_DOMAIN_ID", "banana")
    scenario = REPO / "config" / "scenarios" / "exp2_nonlinear_offset.yaml"
    assert graph.main([str(scenario), "--duration", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "ROS_DOMAIN_ID" in err[0]


def test_namespace_forms():
    assert graph._namespace("vessel2") == "/vessel2"
    assert graph._namespace("/vessel2/") == "/vessel2"
    assert graph._namespace("") == "/"
