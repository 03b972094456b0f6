"""The shipped controller files as one text each, for tests that write variants of them.

``lqg.yaml`` and ``pid.yaml`` name the shared ``estimator.yaml`` (``estimator_file:``);
a variant written elsewhere gets the estimator inlined, so that its estimator keys can be
varied too and the file loads on its own.
"""

from __future__ import annotations

from pathlib import Path

CONTROLLER = Path(__file__).resolve().parents[2] / "config" / "controller"


def controller_text(name: str) -> str:
    """``config/controller/<name>`` with ``estimator_file: estimator.yaml`` inlined."""
    text = (CONTROLLER / name).read_text()
    ref = "estimator_file: estimator.yaml\n"
    assert ref in text, f"{name} no longer names estimator.yaml"
    return text.replace(ref, (CONTROLLER / "estimator.yaml").read_text())
