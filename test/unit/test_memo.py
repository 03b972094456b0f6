"""dp_core.memo: value-keyed results, returned as independent copies."""

from __future__ import annotations

import dataclasses

import numpy as np

from dp_core.memo import memoize


@dataclasses.dataclass(frozen=True)
class _P:
    a: float
    v: np.ndarray


def test_memoize_computes_once_per_value_and_returns_copies():
    calls = []

    @memoize
    def f(x: np.ndarray, p: _P) -> dict:
        calls.append(1)
        return {"sum": x * p.a + p.v}

    x = np.arange(3.0)
    r1 = f(x, _P(2.0, np.ones(3)))
    r1["sum"][:] = -1.0  # a caller's change must not reach the cache
    r2 = f(x.copy(), _P(2.0, np.ones(3)))  # equal values, other objects: a hit
    assert len(calls) == 1
    np.testing.assert_array_equal(r2["sum"], [1.0, 3.0, 5.0])
    f(x, _P(2.0, np.array([1.0, 1.0, 1.5])))  # one element differs: recomputed
    assert len(calls) == 2


def test_designs_follow_their_parameters():
    """A memoized controller design is that of the parameters given, not of an earlier call."""
    from dp_core.lqg import design_gains, load_lqg
    from dp_core.paths import config_path
    from dp_core.vessel import Vessel
    from dp_core.vessel_params import load_vessel

    v = Vessel(load_vessel())
    p = load_lqg(config_path("controller/lqg.yaml"))
    k1 = design_gains(v.M, v.D, p)[0]
    k2 = design_gains(v.M, v.D, dataclasses.replace(p, Q=p.Q * 4.0))[0]
    assert not np.allclose(k1, k2)
    np.testing.assert_array_equal(design_gains(v.M, v.D, p)[0], k1)
