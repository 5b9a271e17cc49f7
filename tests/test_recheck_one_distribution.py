"""The dense re-check reads every constraint family from ONE force distribution per point.

Between grid points the re-check has two candidate distributions of the redundant contact
forces: the one interpolated between the stage's ends and the one that minimises the largest
violation (``result._best_distribution``). A point passes when SOME distribution meets every
family; a family-wise minimum of the two candidates would read each family from whichever
suits it, which no single distribution need do. ``result.one_distribution`` picks one
candidate per point. Oracle: the definition (hypothesis over random violations) and a hand
case where the family-wise minimum is wrong.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from topp_human.result import one_distribution

FAMILIES = ("torque", "contact", "prosthesis")


def test_a_family_is_not_read_from_another_distribution_than_the_rest():
    """Interpolated: torque met, contact violated by 0.1; best: torque violated by 0.05,
    contact met. No single distribution meets both; the best one's largest violation (0.05)
    is the smaller, so both families are read from it. The family-wise minimum would say
    0 and 0: a pass that no distribution gives."""
    lin = {"torque": np.array([0.0]), "contact": np.array([0.1])}
    best = {"torque": np.array([0.05]), "contact": np.array([0.0])}
    got = one_distribution(lin, best)
    assert got["torque"][0] == 0.05 and got["contact"][0] == 0.0
    lenient = {f: np.minimum(lin[f], best[f]) for f in lin}
    assert max(v[0] for v in lenient.values()) == 0.0  # what the old re-check reported


violations = arrays(np.float64, 7, elements=st.floats(0.0, 1.0))


@settings(max_examples=200, deadline=None)
@given(lin=st.tuples(*[violations] * 3), best=st.tuples(*[violations] * 3))
def test_each_point_is_one_candidate_whole_and_the_better_one(lin, best):
    lin = dict(zip(FAMILIES, lin, strict=True))
    best = dict(zip(FAMILIES, best, strict=True))
    got = one_distribution(lin, best)
    worst = {
        name: np.max([d[f] for f in FAMILIES], axis=0)
        for name, d in (("lin", lin), ("best", best), ("got", got))
    }
    for n in range(7):
        whole = [all(got[f][n] == cand[f][n] for f in FAMILIES) for cand in (lin, best)]
        assert any(whole)  # every family of the point from the same candidate
    # the reported worst is the smaller of the two candidates' worsts, never below it
    assert np.array_equal(worst["got"], np.minimum(worst["lin"], worst["best"]))


def test_the_families_must_match():
    with pytest.raises(ValueError, match="families differ"):
        one_distribution({"torque": np.zeros(1)}, {"contact": np.zeros(1)})
