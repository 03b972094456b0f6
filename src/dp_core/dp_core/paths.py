"""Where the project's configuration files are (one search, used by every caller), and
the commands' output folders (:func:`output_folder`).

The YAML files under the repository's ``config/`` folder are the ``dp_config``
package; ``colcon build`` installs them once into ``share/dp_config/``.  They are
found in this order:

1. ``$DP_CONFIG_DIR``, if set (a folder laid out as ``config/``);
2. the share directory of ``dp_config`` in the ament index (``AMENT_PREFIX_PATH``,
   set by sourcing ``install/setup.bash``).

Nothing else is guessed: if neither is there, :func:`config_dir` says so.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

from dp_core.config import ConfigError

__all__ = ["CONFIG_PACKAGE", "config_dir", "config_path", "output_folder"]

#: The colcon package that installs ``config/``.
CONFIG_PACKAGE = "dp_config"


def config_dir() -> Path:
    """The configuration folder (see the module docstring).

    Raises
    ------
    ConfigError
        If ``$DP_CONFIG_DIR`` names no folder, or it is unset and ``dp_config`` is
        not in the ament index.
    """
    env = os.environ.get("DP_CONFIG_DIR")
    if env:
        path = Path(env)
        if not path.is_dir():
            raise ConfigError(f"DP_CONFIG_DIR={env!r}: no such folder")
        return path
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    except ImportError:
        raise ConfigError(
            "configuration not found: set DP_CONFIG_DIR to the repository's config/ folder "
            "(ament_index_python is not installed, so the dp_config package cannot be looked up)"
        ) from None
    try:
        return Path(get_package_share_directory(CONFIG_PACKAGE))
    except (PackageNotFoundError, ValueError, OSError):  # OSError: AMENT_PREFIX_PATH unset
        raise ConfigError(
            f"configuration not found: the {CONFIG_PACKAGE} package is not in the ament index "
            "(source install/setup.bash after colcon build) and DP_CONFIG_DIR is not set"
        ) from None


def config_path(relpath: str | Path) -> Path:
    """``config_dir() / relpath`` (the file need not exist; callers validate it)."""
    return config_dir() / relpath


def output_folder(path: str | Path, option: str = "--out", create: bool = True) -> Path:
    """Create a command's output folder ``path`` (and its parents) and check it is writable.

    Commands call it before their work starts, so that a folder they cannot write fails
    at once, not after the run.  With ``create=False`` nothing is created: the folder, or
    the nearest ancestor that exists, is checked to be a writable folder.

    Raises
    ------
    ConfigError
        One line naming ``option``, the folder and why it cannot be written.
    """
    folder = Path(path)
    if create:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ConfigError(
                f"{option} {folder}: cannot create the folder ({exc.strerror or exc})"
            ) from None
    existing = folder.absolute()
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ConfigError(f"{option} {folder}: cannot create the folder ({os.strerror(errno.ENOTDIR)})")
    if not os.access(existing, os.W_OK | os.X_OK):
        if existing == folder.absolute():
            raise ConfigError(f"{option} {folder}: the folder is not writable")
        raise ConfigError(f"{option} {folder}: cannot create the folder ({os.strerror(errno.EACCES)})")
    return folder
