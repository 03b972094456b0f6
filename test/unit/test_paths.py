"""dp_core.paths: the one search for the configuration folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from dp_core.config import ConfigError
from dp_core.paths import config_dir, config_path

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
