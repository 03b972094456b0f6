"""Project against reference, side by side: ``make fidelity`` -> results/fidelity.{md,json}.

Rows ``{"quantity", "reference", "project", "ratio", "band", "pass"}``:

* mean wave drift X, Y, N in a long-crested JONSWAP sea (Hs 4 m, Tp 10 s, gamma 3.3: the
  exp5/exp6 sea) from 8 directions: reference ``2 int S D d omega`` integrated here from
  the ShipX tables (linear in frequency and heading, its own code) over the whole
  spectrum, and over the band the simulator realises (``WaveParams.band``, 0.5-3 omega_p);
  project = the simulator's realised mean drift ``sum A_i^2 D_i`` (:meth:`Waves.mean_drift`,
  mean of 5 seeds) with ``model: shipx`` (band 5 %): against the whole spectrum with
  ``mean_drift: full_spectrum`` (the supply vessel's default: the simulator's mean drift is
  then its own integral of the table, so these rows check that it applies the right one),
  and the realised components alone against the band's integral (the realisation's check);
  with the symmetric parametric hull and with
  the asymmetric one of ``config/vessel/supply_wave_hull.yaml`` (``model: parametric_hull``, 30 %;
  its shape parameters were fitted to these rows at Tp 10 s, so the same rows at Tp 8 s and
  12 s are given as its check);
* the same with ``model: shipx`` and ``mean_drift: full_spectrum`` in sea states those rows
  do not cover: long-crested at Tp 8 and 12 s, and short-crested (``cos^2s``, s = 2) at
  Tp 10 s against a 181-point direction quadrature (band 5 %);
* first-order motion RAO amplitudes (surge, sway, yaw) at 3 frequencies x 4 headings:
  ShipX's motion RAOs against the project's wave-frequency motion model driven by ShipX's
  force RAOs (:class:`dp_core.wave_motion.WaveFrequencyMotion`, band 30 %), and against the
  motion of ``first_order_motion: rao`` (:class:`dp_core.rao_motion.RaoWaveMotion`, the supply
  vessel's default) as realised in the time domain (band 5 %);
* wind coefficients C_X, C_Y, C_N against Blendermann's (1994) formulas written out here
  with the same areas (band 5 %);
* current load (2 kn) from 0, 45, 90 deg against cross-flow strip theory (ITTC-1957
  friction in surge, Hoerner's 2-D drag on the Lpp x T profile in sway, the Munk moment
  in yaw), for the simulator's load (eq. 20, with the linear damping) and the cross-flow
  drag alone (band 30 %).

A row passes when ``|project - reference| <= band * max(|reference|, floor)``; ``floor``
is a tenth of the largest reference of the same quantity, so that near-zero entries
(surge drift in beam seas, say) are judged against the quantity's own scale.  Works from
the repository's compact ShipX copy (no .mat needed).  Exit 0 even with failed rows.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src" / "dp_core"))

import numpy as np  # noqa: E402

from dp_core.environment import load_hull_shape  # noqa: E402
from dp_core.environment.shipx import load_shipx, shipx_wave_loads  # noqa: E402
from dp_core.environment.spectra import cos2s_spreading, jonswap  # noqa: E402
from dp_core.environment.wave_loads import ParametricWaveLoads  # noqa: E402
from dp_core.environment.waves import WaveParams, Waves  # noqa: E402
from dp_core.environment.wind import BLENDERMANN, Wind, WindParams  # noqa: E402
from dp_core.rao_motion import RaoWaveMotion  # noqa: E402
from dp_core.vessel import Vessel  # noqa: E402
from dp_core.vessel_params import load_vessel  # noqa: E402
from dp_core.wave_motion import WaveFrequencyMotion  # noqa: E402

NPZ = ROOT / "config" / "vessel" / "supply_shipx.npz"
VESSEL = ROOT / "config" / "vessel" / "supply.yaml"
HULL = ROOT / "config" / "vessel" / "supply_wave_hull.yaml"
SEA = {"hs": 4.0, "tp": 10.0, "gamma": 3.3}
CHECK_TP = (8.0, 12.0)  # s: sea states the hull shape was not fitted on
DIRECTIONS = (0, 45, 90, 135, 180, 225, 270, 315)  # waves FROM, deg off the bow (0 = head sea)
DRIFT_SEEDS = (1, 2, 3, 4, 5)
BANDS = {"shipx": 0.05, "parametric": 0.30, "parametric_hull": 0.30, "motion": 0.30, "wind": 0.05,
         "current": 0.30}  # fmt: skip


def _interp_table(freqs: np.ndarray, heads: np.ndarray, table: np.ndarray, omega: np.ndarray, beta: float):
    """Linear in heading (periodic) then in frequency, 0 at omega = 0: independent of MssWaveLoads."""
    h = np.append(heads, 2 * math.pi)
    t = np.concatenate([table, table[..., :1]], axis=-1)
    b = beta % (2 * math.pi)
    j = int(np.searchsorted(h, b, side="right") - 1)
    u = (b - h[j]) / (h[j + 1] - h[j])
    col = (1 - u) * t[..., j] + u * t[..., j + 1]  # (..., nf)
    f = np.concatenate([[0.0], freqs])
    col = np.concatenate([np.zeros((*col.shape[:-1], 1)), col], axis=-1)
    return np.stack([np.interp(omega, f, c) for c in col.reshape(-1, f.size)]).reshape(*col.shape[:-1], -1)


def _judge(rows: list[dict[str, Any]], quantity: str, ref: float, proj: float, band: float, floor: float):
    scale = max(abs(ref), floor)
    rows.append(
        {
            "quantity": quantity,
            "reference": float(ref),
            "project": float(proj),
            "ratio": float(proj / ref) if abs(ref) > 1e-12 * max(floor, 1.0) else None,
            "band": band,
            "pass": bool(abs(proj - ref) <= band * scale),
        }
    )


def _reference_drift(wave: Any, omega: np.ndarray, spec: np.ndarray, d: float, th: float = 0.0) -> np.ndarray:
    """``2 int S D d omega`` (3,) of the ShipX table for waves from ``d + th`` deg/rad off the bow."""
    beta = math.radians(d) + th + math.pi  # MSS heading: direction of travel relative to the bow
    return 2.0 * np.trapezoid(
        spec * _interp_table(wave.freqs, wave.headings, wave.drift, omega, beta), omega, axis=-1
    )


def _realised_drift(model: Any, p: WaveParams, full: bool) -> np.ndarray:
    """The simulator's mean drift at heading 0, averaged over ``DRIFT_SEEDS``."""
    return np.mean(
        [Waves(p, model, seed=k, full_spectrum_drift=full).mean_drift(0.0) for k in DRIFT_SEEDS], axis=0
    )


def _judge_drift(rows: list, ref: dict, proj: dict, label: str, band: float) -> None:
    """One row per DOF and direction; the floor is a tenth of the DOF's largest reference."""
    for k, dof in enumerate(("X", "Y", "N")):
        floor = 0.1 * max(abs(ref[d][k]) for d in DIRECTIONS)
        for d in DIRECTIONS:
            _judge(rows, f"mean drift {dof}, waves from {d} deg, {label}", ref[d][k], proj[d][k], band, floor)


def drift_rows(vp: Any, tp: float = SEA["tp"], hull_only: bool = False) -> list[dict[str, Any]]:
    wave, _ = load_shipx(NPZ)
    p0 = WaveParams(hs=SEA["hs"], tp=tp, gamma=SEA["gamma"])
    grids = {"full": np.linspace(0.02, 4.0, 4000), "band": np.linspace(*p0.band, 4000)}
    ref: dict[str, dict[int, np.ndarray]] = {"full": {}, "band": {}}
    for key, omega in grids.items():
        s = jonswap(omega, SEA["hs"], tp, SEA["gamma"])
        for d in DIRECTIONS:
            ref[key][d] = _reference_drift(wave, omega, s, d)
    shipx = shipx_wave_loads(NPZ)
    models = {"shipx": shipx, "shipx_full": shipx, "parametric": ParametricWaveLoads.from_vessel(vp),
              "parametric_hull": ParametricWaveLoads.from_vessel(vp, hull=load_hull_shape(HULL))}  # fmt: skip
    rows: list[dict[str, Any]] = []
    runs = [("shipx", "band", "shipx, ShipX over the realised band"), ("shipx_full", "full", "shipx"),
            ("parametric", "full", "parametric"), ("parametric_hull", "full", "parametric_hull")]  # fmt: skip
    if hull_only:
        runs = [("parametric_hull", "full", f"parametric_hull, Tp {tp:g} s")]
        models = {"parametric_hull": models["parametric_hull"]}
    proj: dict[str, dict[int, np.ndarray]] = {}
    for name, model in models.items():
        proj[name] = {}
        for d in DIRECTIONS:
            p = WaveParams(hs=SEA["hs"], tp=tp, gamma=SEA["gamma"], direction_from=math.radians(d))
            proj[name][d] = _realised_drift(
                model, p, full=name.endswith("_full")
            )  # mean_drift: full_spectrum
    for name, key, label in runs:
        _judge_drift(rows, ref[key], proj[name], label, BANDS[name.removesuffix("_full")])
    return rows


def motion_rows(vp: Any) -> list[dict[str, Any]]:
    _, motion = load_shipx(NPZ)
    model = WaveFrequencyMotion(vp.M_RB, vp.wave_frequency, 0.05)
    loads = shipx_wave_loads(NPZ)
    omegas = (0.5, 0.63, 0.8)
    cases = {}
    for d in (180, 135, 90, 45):  # waves FROM, off the bow: following, stern-quartering, beam, bow-quartering
        beta = math.radians(d) + math.pi
        om = np.array(omegas)
        f = loads.force_complex(om, np.full_like(om, beta))  # (3, n)
        proj = np.abs(np.einsum("nij,jn->in", model.response(om), f))
        ref = _interp_table(motion.freqs, motion.headings, motion.motion_amp, om, beta)
        cases[d] = (om, ref, proj)
    return _motion_judged(cases, "{w:.2f} rad/s", BANDS["motion"])


def shipx_sea_state_rows() -> list[dict[str, Any]]:
    """ShipX mean drift with ``mean_drift: full_spectrum`` in sea states the Tp 10 s rows do
    not cover: long-crested at Tp 8 and 12 s, and short-crested (cos^2s, s = 2) at Tp 10 s
    against a 181-point direction quadrature of the table integral (band 5 %)."""
    wave, _ = load_shipx(NPZ)
    model = shipx_wave_loads(NPZ)
    omega = np.linspace(0.02, 4.0, 4000)
    theta = np.linspace(-0.5 * math.pi, 0.5 * math.pi, 181)
    cases = [(tp, 0.0) for tp in CHECK_TP] + [(SEA["tp"], 2.0)]
    rows: list[dict[str, Any]] = []
    for tp, s in cases:
        spec = jonswap(omega, SEA["hs"], tp, SEA["gamma"])
        dirs, w = (np.zeros(1), np.ones(1)) if s == 0.0 else (theta, cos2s_spreading(theta, s))
        ref, proj = {}, {}
        for d in DIRECTIONS:
            per = [_reference_drift(wave, omega, spec, d, th) for th in dirs]
            ref[d] = np.asarray(per[0]) if s == 0.0 else np.trapezoid(np.array(per).T * w, dirs, axis=-1)
            p = WaveParams(
                hs=SEA["hs"], tp=tp, gamma=SEA["gamma"], direction_from=math.radians(d), spreading=s
            )
            proj[d] = _realised_drift(model, p, full=True)
        label = f"shipx, Tp {tp:g} s" + ("" if s == 0.0 else f", spreading {s:g}")
        _judge_drift(rows, ref, proj, label, BANDS["shipx"])
    return rows


def _motion_judged(cases: dict, label: str, band: float) -> list[dict[str, Any]]:
    """Rows of motion RAO amplitudes, ``cases[d] = (omegas, reference (3, n), project (3, n))``
    for waves from ``d`` deg; ``label`` formats the frequency ``w`` at the end of the name."""
    rows: list[dict[str, Any]] = []
    for k, (dof, unit) in enumerate((("surge", "m/m"), ("sway", "m/m"), ("yaw", "rad/m"))):
        floor = 0.1 * max(float(np.max(r[k])) for _, r, _ in cases.values())
        for d, (om, ref, proj) in cases.items():
            for i, w in enumerate(om):
                if ref[k, i] < floor:  # e.g. sway in following seas: nothing to compare
                    continue
                name = f"motion RAO {dof} ({unit}), waves from {d} deg, " + label.format(w=w)
                _judge(rows, name, ref[k, i], proj[k, i], band, floor)
    return rows


def rao_motion_rows() -> list[dict[str, Any]]:
    """The motion of ``first_order_motion: rao`` as realised: a long-crested sea per heading
    drives :class:`dp_core.rao_motion.RaoWaveMotion` (vessel at rest at the origin); the
    complex response at every component's frequency is recovered from 1 h of the motion by
    least squares and compared with ShipX's motion RAO at that frequency."""
    _, motion = load_shipx(NPZ)
    loads = shipx_wave_loads(NPZ)
    t = np.arange(0.0, 3600.0, 0.5)
    cases = {}
    for d in (180, 135, 90, 45):
        p = WaveParams(hs=SEA["hs"], tp=10.0, gamma=SEA["gamma"], direction_from=math.radians(d))
        waves = Waves(p, loads, seed=1)
        wm = RaoWaveMotion(waves, motion)
        x = np.array([wm.at(tk, np.zeros(3))[:3] for tk in t])  # (nt, 3)
        c = waves.components
        phase = np.outer(t, c.omega) + c.phase
        basis = np.hstack([np.cos(phase), -np.sin(phase)])
        coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
        n = c.omega.size
        realised = np.abs(coef[:n] + 1j * coef[n:]).T / c.amplitude  # (3, n)
        pick = [int(np.argmin(np.abs(c.omega - w))) for w in (0.5, 0.63, 0.8)]
        om = c.omega[pick]
        ref = _interp_table(motion.freqs, motion.headings, motion.motion_amp, om, math.radians(d) + math.pi)
        cases[d] = (om, ref, realised[:, pick])
    return _motion_judged(cases, "{w:.3f} rad/s, rao", BANDS["shipx"])


def blendermann(row: Any, gamma: float, a_f: float, a_l: float, s_l: float) -> tuple[float, float, float]:
    """Blendermann (1994) as in Fossen (2021) eq. 10.27-10.30, written out independently."""
    cdl_af = row.cd_l_bow if abs(gamma) <= math.pi / 2 else row.cd_l_stern
    cdl = cdl_af * a_f / a_l
    den = 1.0 - 0.5 * row.delta * (1.0 - cdl / row.cd_t) * math.sin(2.0 * gamma) ** 2
    cx = -cdl_af * math.cos(gamma) / den
    cy = row.cd_t * math.sin(gamma) / den
    cn = (s_l - 0.18 * (abs(gamma) - math.pi / 2)) * cy
    return cx, cy, cn


def wind_rows(vp: Any) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    v = 20.0
    q = 0.5 * 1.226 * v * v
    row = BLENDERMANN["offshore_supply"]
    gammas = (0, 30, 60, 90, 120, 150, 180)
    refs, projs = {}, {}
    for g in gammas:
        # wind from g deg off the starboard bow; Fossen's gamma_rw = -(angle from) for a vessel at rest
        w = Wind(WindParams(mean_speed=v, direction_from=math.radians(g), gusts=False), vp)
        tau = w.force(0.0, np.zeros(3), np.zeros(3))
        projs[g] = (tau[0] / (q * vp.area_frontal_wind), tau[1] / (q * vp.area_lateral_wind),
                    tau[2] / (q * vp.area_lateral_wind * vp.loa))  # fmt: skip
        refs[g] = blendermann(row, -math.radians(g), vp.area_frontal_wind, vp.area_lateral_wind, 0.1)
    for k, c in enumerate(("C_X", "C_Y", "C_N")):
        floor = 0.1 * max(abs(refs[g][k]) for g in gammas)
        for g in gammas:
            _judge(rows, f"wind {c}, wind from {g} deg", refs[g][k], projs[g][k], BANDS["wind"], floor)
    return rows


def current_rows(vp: Any) -> list[dict[str, Any]]:
    """Current from 0/45/90 deg at 2 kn on the vessel at rest against cross-flow strip theory."""
    rows: list[dict[str, Any]] = []
    vessel = Vessel(vp)
    u = 2.0 * 1852.0 / 3600.0
    rho, nu_k = vp.rho_water, 1.19e-6
    wetted = 1820.0  # m^2, MSS supply.mat vessel.main.S
    a11, a22 = vp.M_A[0, 0], vp.M_A[1, 1]
    cy_2d = 0.70  # Hoerner 2-D section drag at B/2T = 1.6 (config/vessel/supply.yaml)
    out: dict[str, dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]]] = {}
    for ang in (0, 45, 90):
        g = math.radians(ang)
        uc, vc = u * math.cos(g), u * math.sin(g)  # flow over the hull towards the stern / to port
        un = abs(uc)
        rn = max(un * vp.lpp / nu_k, 1e5)
        cf = 0.075 / (math.log10(rn) - 2.0) ** 2
        x_ref = -0.5 * rho * wetted * 1.25 * cf * un * un
        y_ref = -0.5 * rho * cy_2d * vp.lpp * vp.draft * vc * abs(vc)
        n_ref = -(a22 - a11) * uc * vc  # Munk moment on the hull moving at (u_r, v_r) through the water
        ref = np.array([x_ref, y_ref, n_ref])
        cur_ned = (-uc, -vc)  # current coming from ang deg off the bow of a north-facing vessel
        full = vessel.current_load(np.zeros(3), np.zeros(3), cur_ned)
        drag = -vessel.crossflow_drag(np.array([uc, vc, 0.0]))
        out[ang] = (ref, full, drag)
    for k, dof in enumerate(("X", "Y", "N")):
        floor = 0.1 * max(abs(out[a][0][k]) for a in out)
        for a, (ref, full, drag) in out.items():
            if abs(ref[k]) < 1e-9 and abs(full[k]) < 1e-3 and abs(drag[k]) < 1e-3:
                continue  # zero by symmetry in both
            _judge(rows, f"current load {dof}, from {a} deg, simulator (eq. 20)", ref[k], full[k],
                   BANDS["current"], floor)  # fmt: skip
            _judge(rows, f"current load {dof}, from {a} deg, cross-flow drag only", ref[k], drag[k],
                   BANDS["current"], floor)  # fmt: skip
    return rows


def _fmt(x: float | None) -> str:
    if x is None:
        return "-"
    return f"{x:.3g}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "results")
    a = ap.parse_args(argv)
    vp = load_vessel(VESSEL)
    sections = {
        "Mean wave drift (Hs 4 m, Tp 10 s, long-crested; N, N*m; reference ShipX)": drift_rows(vp),
        **{
            f"Mean wave drift of the asymmetric parametric hull at Tp {tp:g} s (not fitted there; "
            "reference ShipX)": drift_rows(vp, tp, hull_only=True)
            for tp in CHECK_TP
        },
        "Mean wave drift of `model: shipx` with `mean_drift: full_spectrum` in other sea states "
        "(Hs 4 m; N, N*m; reference ShipX)": shipx_sea_state_rows(),
        "First-order motion RAO amplitudes (reference ShipX motion RAOs)": motion_rows(vp),
        "First-order motion of `first_order_motion: rao`, realised (the supply vessel's default; "
        "reference ShipX motion RAOs)": rao_motion_rows(),
        "Wind coefficients (reference Blendermann 1994, same areas)": wind_rows(vp),
        "Current load at 2 kn (reference cross-flow strip theory; N, N*m)": current_rows(vp),
    }
    rows = [r for rs in sections.values() for r in rs]
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "fidelity.json").write_text(json.dumps({"rows": rows}, indent=1) + "\n")
    lines = [
        "# Fidelity: project vs reference",
        "",
        "Written by `make fidelity` (tools/fidelity.py; its docstring defines every reference).",
        "A row passes when |project - reference| <= band x max(|reference|, a tenth of the largest",
        "reference of the same quantity). Mean drift of the project: the simulator's realised mean",
        f"drift, averaged over seeds {', '.join(map(str, DRIFT_SEEDS))}; the `shipx` rows with",
        "`mean_drift: full_spectrum` (the supply vessel's default: the mean drift is the simulator's",
        "own spectral integral of the table), the band rows (the realised components) and the",
        "parametric ones without it.",
        "",
    ]
    for title, rs in sections.items():
        n_pass = sum(r["pass"] for r in rs)
        lines += [f"## {title}", "", f"{n_pass} of {len(rs)} rows pass.", ""]
        lines += ["| quantity | reference | project | ratio | band | pass |", "|---|---|---|---|---|---|"]
        for r in rs:
            lines.append(
                f"| {r['quantity']} | {_fmt(r['reference'])} | {_fmt(r['project'])} | {_fmt(r['ratio'])} | "
                f"{r['band']:.0%} | {'pass' if r['pass'] else '**fail**'} |"
            )
        lines.append("")
    (a.out / "fidelity.md").write_text("\n".join(lines) + "\n")
    n_pass = sum(r["pass"] for r in rows)
    print(f"{a.out / 'fidelity.md'}: {n_pass} of {len(rows)} rows pass")
    for title, rs in sections.items():
        print(f"  {title}: {sum(r['pass'] for r in rs)}/{len(rs)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
