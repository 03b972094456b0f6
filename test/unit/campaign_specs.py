"""A small exp6 campaign spec for the campaign tests."""

from __future__ import annotations

from pathlib import Path

SCENARIO = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp6_full_environment_noise.yaml"


def write_spec(tmp: Path, body: str = "", seeds: str = "{from: 1, to: 2}", name: str = "spec.yaml") -> Path:
    """A small exp6 campaign: 30 s per case, 10 s warm-up."""
    text = (
        "campaign:\n"
        f"  scenario: {SCENARIO}\n"
        "  duration: {value: 30, unit: s}\n"
        f"  seeds: {seeds}\n"
        "  set:\n"
        "    evaluation.warmup: {value: 10, unit: s}\n"
        f"{body}"
    )
    p = tmp / name
    p.write_text(text)
    return p
