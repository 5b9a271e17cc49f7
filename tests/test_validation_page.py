"""``docs/validation.md``'s table is the stored predictions', and they are the code's.

Oracles:

* The page's table is what ``benchmarks/validation.py --load docs/validation-predicted.json``
  prints (the table function reads only the stored predictions and the measured CSV).
* A fresh solve at the stored step lengths of the young men (the default subject) gives the
  stored speeds: at the pattern's own step length and at the predicted fastest step length
  (same settings, 60 stages, one grid). The fit at a step length depends only on the step
  length (``docs/step-path.md``), so a fresh solve must reproduce them to the fixed point's
  accuracy (1e-6 relative in the speed, :data:`RTOL`). A fresh search over step lengths takes
  minutes per group; this checks the predictions are current without it.
"""

import importlib.util
import json
from pathlib import Path

import pytest

import topp_human as th

ROOT = Path(__file__).resolve().parents[1]
PREDICTED = json.loads((ROOT / "docs" / "validation-predicted.json").read_text(encoding="utf-8"))
#: Relative agreement of a fresh speed with the stored one [-]: the fixed point's tolerance.
RTOL = 1e-6


def _benchmark():
    spec = importlib.util.spec_from_file_location("validation_bench", ROOT / "benchmarks" /
                                                  "validation.py")  # fmt: skip
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_page_shows_the_stored_predictions():
    bench = _benchmark()
    doc = PREDICTED
    table = bench.table(doc["predictions"], doc["n_grid"], doc["female_body"], doc["xtol"])
    page = (ROOT / "docs" / "validation.md").read_text(encoding="utf-8")
    assert table in page


@pytest.mark.parametrize("which", ["pattern's own", "fastest"])
def test_the_stored_speeds_of_the_young_men_are_fresh(which):
    pred = next(p for p in PREDICTED["predictions"]
                if (p["sex"], p["age group"]) == ("male", "18-25"))  # fmt: skip
    subject = th.Subject(mass=pred["mass [kg]"], height=pred["height [m]"], sex="male",
                         age_group="18-25")  # fmt: skip
    if which == "fastest":
        d, speed = pred["step length [m]"], pred["speed [m/s]"]
    else:
        d, speed = pred["pattern step length [m]"], pred["speed at pattern step length [m/s]"]
    r = th.solve(subject, step_length=d, n_grid=PREDICTED["n_grid"], grid_tolerance=None)
    assert r.average_speed == pytest.approx(speed, rel=RTOL)
