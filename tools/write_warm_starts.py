"""Fit the default subject cold and write the path fit's warm-start table (maintainers).

Run after changing the path's formulas or the fit's defaults (``tests/test_path.py`` says when
the shipped table is stale)::

    python tools/write_warm_starts.py [TARGET]

It fits the default subject at the pattern's own step length for both rear-foot contact models
and both hip references (default fit options, default pattern), with the default feet (sole
patches) and with point contacts (the paper's), and writes
``topp_human/data/path_warm_starts.json`` (or TARGET).
"""

from __future__ import annotations

import json
import sys
from itertools import product
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from topp_human.path.construction import HIP_REFERENCES  # noqa: E402
from topp_human.path.fit import WARM_START_FILE, warm_key  # noqa: E402
from topp_human.path.phases import CONTACT_MODELS  # noqa: E402
from topp_human.path.step_path import StepPath  # noqa: E402
from topp_human.pattern import load_pattern  # noqa: E402
from topp_human.subject import FootGeometry, Subject  # noqa: E402

#: The feet fitted: the default (sole patches) and point contacts (the paper's).
FEET = (FootGeometry(), FootGeometry(heel_depth=0.0, ball_depth=0.0))


def write_warm_starts(target=None) -> dict:
    """Fit and write the table; returns it."""
    table = {}
    for foot, contact, hip in product(FEET, CONTACT_MODELS, HIP_REFERENCES):
        fitted = StepPath(
            Subject(foot=foot), load_pattern(None), None, rear_toe=contact,
            hip_reference=hip, warm=False,
        )  # fmt: skip
        table[warm_key(fitted.model, fitted.fit_options)] = {
            "step_length": fitted.step_length,
            "parameters": [float(v) for v in fitted.parameters],
        }
    default = Path(__file__).resolve().parents[1] / "topp_human" / "data" / WARM_START_FILE
    target = Path(target) if target is not None else default
    target.write_text(json.dumps(table, indent=1) + "\n", encoding="utf-8")
    return table


if __name__ == "__main__":
    write_warm_starts(sys.argv[1] if len(sys.argv) > 1 else None)
