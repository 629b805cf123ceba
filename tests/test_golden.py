"""Results stay what they were: a handful of runs (simulate at three speeds of two presets, static
and modal, a short bifurcation, a short sweep) against the values recorded in tests/data/golden.npz
(tests/golden_cases.py records them and states how the tolerances were measured).

Across machines the floats agree to a stated tolerance (golden_cases.RTOL: compiled kernels and
BLAS round differently on another CPU); on one machine the same run twice is bit for bit. A change
that moves these numbers on purpose (a physics fix) re-records them with
``python tests/golden_cases.py --write`` and says so in its commit. Variables added to a result
since the recording are allowed; every recorded one must be there, within its tolerance, under its
new name where the CF conventions renamed it (analysis.conventions.RENAMES: the values are the same).
"""

from __future__ import annotations

import numpy as np
import pytest

from epicycle.analysis.conventions import RENAMES
from golden_cases import RTOL, compute, differences, load

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def now():
    return compute()


def _renamed(recorded: dict) -> dict:
    return {case: {RENAMES.get(var, var): v for var, v in vs.items()} for case, vs in recorded.items()}


def test_recorded_results_are_reproduced_within_the_stated_tolerance(now):
    diffs = differences(_renamed(load()), now)
    assert not diffs, "\n".join(diffs)


def test_the_same_runs_twice_on_one_machine_are_bit_for_bit(now):
    again = compute()
    assert set(again) == set(now)
    for case in now:
        assert set(again[case]) == set(now[case]), case
        for var, v in now[case].items():
            assert np.array_equal(v, again[case][var], equal_nan=v.dtype.kind == "f"), f"{case} / {var}"


def test_the_comparison_catches_a_change_beyond_the_tolerance_and_passes_one_within(now):
    """The tolerance is not so loose that a physics change passes: a relative change of 10x the
    tolerance in one value of any float variable is caught, one of 0.1x is not."""
    recorded = _renamed(load())
    case, var = "simulate ravigneaux-paper 2401", "mesh_force"
    base = recorded[case][var]
    i = int(np.argmax(np.abs(base)))
    for factor, caught in ((10.0, True), (0.1, False)):
        moved = {c: dict(vs) for c, vs in recorded.items()}
        changed = base.copy()
        changed.flat[i] += factor * RTOL["simulate"] * np.abs(base).max()
        moved[case][var] = changed
        assert bool(differences(moved, now)) == caught, factor
    # a discrete result (a motion class) is compared exactly
    moved = {c: dict(vs) for c, vs in recorded.items()}
    cls = recorded["bifurcation ravigneaux-paper"]["motion_class"].copy()
    cls.flat[0] += 1
    moved["bifurcation ravigneaux-paper"]["motion_class"] = cls
    assert any("motion_class" in d for d in differences(moved, now))
