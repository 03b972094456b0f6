"""dp_core.paths: the one search for the configuration folder; commands' output folders."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from dp_core.config import ConfigError
from dp_core.paths import config_dir, config_path, output_folder

REPO = Path(__file__).resolve().parents[2]


def test_env_var_wins(monkeypatch, tmp_path):
    monkeypatch.setenv("DP_CONFIG_DIR", str(tmp_path))
    assert config_dir() == tmp_path
    assert config_path("vessel/supply.yaml") == tmp_path / "vessel" / "supply.yaml"


def test_env_var_naming_no_folder_is_an_error(monkeypatch, tmp_path):
    monkeypatch.setenv("DP_CONFIG_DIR", str(tmp_path / "missing"))
    with pytest.raises(ConfigError, match="no such folder"):
        config_dir()


def test_ament_index_lookup(monkeypatch, tmp_path):
    # A minimal ament prefix with the dp_config package registered.
    (tmp_path / "share" / "ament_index" / "resource_index" / "packages").mkdir(parents=True)
    (tmp_path / "share" / "ament_index" / "resource_index" / "packages" / "dp_config").touch()
    (tmp_path / "share" / "dp_config").mkdir()
    monkeypatch.delenv("DP_CONFIG_DIR", raising=False)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    assert config_dir() == tmp_path / "share" / "dp_config"


def test_nothing_found_says_what_to_do(monkeypatch, tmp_path):
    monkeypatch.delenv("DP_CONFIG_DIR", raising=False)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    with pytest.raises(ConfigError, match="DP_CONFIG_DIR"):
        config_dir()


def test_repository_config_is_what_tests_use():
    assert config_dir().resolve() == (REPO / "config").resolve()


def test_output_folder_created_with_its_parents(tmp_path):
    assert output_folder(tmp_path / "a" / "b") == tmp_path / "a" / "b"
    assert (tmp_path / "a" / "b").is_dir()
    assert output_folder(tmp_path / "a" / "b") == tmp_path / "a" / "b"  # existing: fine


@pytest.mark.parametrize("create", [True, False])
def test_output_folder_under_a_file_is_one_line(tmp_path, create):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    with pytest.raises(ConfigError) as exc:
        output_folder(blocker / "x" / "y", option="--out", create=create)
    assert str(exc.value) == f"--out {blocker / 'x' / 'y'}: cannot create the folder (Not a directory)"
    with pytest.raises(ConfigError, match="cannot create the folder"):
        output_folder(blocker, create=create)


def test_output_folder_check_only_creates_nothing(tmp_path):
    assert output_folder(tmp_path / "new" / "deeper", create=False) == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_output_folder_read_only_is_one_line(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(ConfigError, match="the folder is not writable"):
            output_folder(ro)
        with pytest.raises(ConfigError, match="cannot create the folder"):
            output_folder(ro / "sub", create=False)
    finally:
        ro.chmod(0o700)
