"""topp_human.fastest: the fastest step over step lengths.

Oracles:

* A brute-force sweep: :func:`topp_human.solve` at every point of a grid of step lengths that
  :func:`fastest` is not given (only its coarser sweep is). The search must find a step at least
  as fast as every grid point, less :data:`SPEED_TOL`, at a step length within one grid spacing
  of the grid's fastest.
* The identity of a periodic step: its average speed is its step length over its step time.

The search runs on the kinematic path (``path_fit="kinematic"``) of the previous default model
(point contacts, ``strength_calibration="winter1991"``: :data:`SUBJECT`), whose speed is a
smooth, single-peaked function of the step length (about 3.13 km/h at 0.60-0.62 m, falling on
both sides; the legs cannot span 0.78 m) and whose steps pass the dense re-check on 60 stages at
these step lengths (the default feet's sole patches need about 120 at 0.55-0.6 m, which would
make the sweep several times slower; the search does not depend on the contact model). The
dynamically consistent fit has several local minima, and its speed jumps by about 4 % between
neighbouring step lengths (``docs/validation.md``), so no grid search can pin its maximum to
better than that.
"""

import numpy as np
import pytest

import topp_human as th
from topp_human.fastest import STEP_LENGTH_LIMITS

OPTIONS = {"n_grid": 60, "grid_tolerance": None, "path_fit": "kinematic"}
#: The previous default model: the paper's point contacts and Winter 1991's calibration.
SUBJECT = th.Subject(
    foot=th.subject.FootGeometry(heel_depth=0, ball_depth=0), strength_calibration="winter1991"
)
#: The brute-force grid [m] and its spacing: the speed's peak lies inside it.
GRID = (0.52, 0.56, 0.60, 0.64, 0.68)
SPACING = 0.04
#: The search's coarse sweep [m]: none of it on GRID; 0.86 m is beyond the legs' reach.
SWEEP = (0.50, 0.62, 0.74, 0.86)
XTOL = 0.01  # [m]
#: Relative speed tolerance against the grid's fastest: the search's final bracket is 1 cm
#: wide, and over 2 cm around the peak the grid's speed changes by 0.3 % (0.60 to 0.62 m).
SPEED_TOL = 0.005


@pytest.fixture(scope="module")
def brute():
    return [th.solve(SUBJECT, step_length=d, **OPTIONS).average_speed for d in GRID]


@pytest.fixture(scope="module")
def search():
    return th.fastest(SUBJECT, step_lengths=SWEEP, xtol=XTOL, **OPTIONS)


def test_fastest_agrees_with_a_brute_force_sweep(brute, search):
    assert search.found
    assert search.speed >= max(brute) * (1.0 - SPEED_TOL)
    best = GRID[int(np.argmax(brute))]
    assert abs(search.step_length - best) <= SPACING
    # the grid's peak is inside it (else the test would not test the refinement)
    assert 0 < int(np.argmax(brute)) < len(GRID) - 1
    # the optimum is refined, not one of the coarse points
    assert search.step_length not in SWEEP
    assert search.bracket[1] - search.bracket[0] <= XTOL
    assert search.bracket[0] <= search.step_length <= search.bracket[1]


def test_the_optimum_is_a_step_at_its_step_length(search):
    again = th.solve(SUBJECT, step_length=search.step_length, **OPTIONS)
    assert again.average_speed == pytest.approx(search.speed, rel=1e-9)
    assert search.result.path.step_length == pytest.approx(search.step_length, rel=1e-12)
    # average speed = step length / step time (a periodic step)
    assert search.step_length / search.step_time == pytest.approx(search.speed, rel=1e-9)
    best = max(p.speed for p in search.sweep if p.speed is not None)
    assert search.speed == best


def test_step_lengths_without_a_path_are_reported(search):
    tried = [p.step_length for p in search.sweep]
    assert tried == sorted(tried)
    assert set(SWEEP) <= set(tried)  # nothing dropped
    far = next(p for p in search.sweep if p.step_length == 0.86)
    assert far.status == "no path" and far.speed is None and far.step_time is None
    assert "valid range" in far.reason
    assert "no path" in search.to_text()
    assert far.step_length > search.valid_range[1]
    assert not search.at_edge


def test_step_lengths_without_a_step_are_reported():
    # with friction 0.05 no step of the default subject keeps its feet on the ground
    res = th.fastest(step_lengths=(0.55, 0.65), refine=True, friction=0.05, **OPTIONS)
    assert not res.found and res.speed is None and res.result is None
    assert [p.status for p in res.sweep] == ["no step", "no step"]
    assert all(p.reason for p in res.sweep)
    assert "no step at any step length" in res.summary()


@pytest.mark.parametrize(
    ("step_lengths", "shown"),
    [
        ((0.5, -0.1), "-0.1"),
        ((0.5, 0.0), "0.0"),
        ((0.5, float("nan")), "nan"),
        ((0.5, 5.0), "5.0"),
        ((0.5, 0.1), "0.1"),
        ((0.5, "long"), "'long'"),
        ((0.6,), "(0.6,)"),
        ((0.6, 0.6), "(0.6, 0.6)"),
        ("0.5,0.6", "'0.5,0.6'"),
    ],
)
def test_bad_step_lengths_raise_config_error_with_the_value(step_lengths, shown):
    with pytest.raises(th.ConfigError) as err:
        th.fastest(step_lengths=step_lengths, **OPTIONS)
    assert shown in str(err.value)


def test_out_of_range_message_gives_the_range():
    own = th.step_path().pattern_step_length
    with pytest.raises(th.ConfigError, match="out of range") as err:
        th.fastest(step_lengths=(0.5, 5.0), **OPTIONS)
    text = str(err.value)
    assert f"{STEP_LENGTH_LIMITS[1] * own:.3f}" in text and "step_lengths=None" in text


@pytest.mark.parametrize(
    "kwargs",
    [{"xtol": 0.0}, {"xtol": -1e-3}, {"step_length": 0.6}, {"refine": "yes"}],
)
def test_bad_options_raise_config_error(kwargs):
    with pytest.raises(th.ConfigError, match=str(next(iter(kwargs)))):
        th.fastest(step_lengths=(0.5, 0.6), **kwargs)


def test_plot_marks_the_step_lengths_without_a_step(search):
    import matplotlib.pyplot as plt

    fig = search.plot()
    ax = fig.axes[0]
    labels = {line.get_label(): line for line in ax.get_lines()}
    assert "no path" in labels
    assert list(labels["no path"].get_xdata()) == [0.86]
    ok = [p for p in search.sweep if p.status == "ok"]
    curve = labels["fastest step at D_s"]
    np.testing.assert_allclose(curve.get_ydata(), [3.6 * p.speed for p in ok])
    assert "km/h" in ax.get_ylabel() and "[m]" in ax.get_xlabel()
    plt.close(fig)


def test_cli_fastest(search, capsys, tmp_path):
    from topp_human.cli import main

    config = tmp_path / "subject.toml"  # SUBJECT
    config.write_text('[subject]\nstrength_calibration = "winter1991"\n'
                      "[subject.foot]\nheel_depth = 0.0\nball_depth = 0.0\n")  # fmt: skip
    code = main(
        ["fastest", str(config), "--step-lengths", ",".join(map(str, SWEEP)), "--xtol", str(XTOL),
         "--n-grid", "60", "--grid-tolerance", "off", "--path-fit", "kinematic",
         "--plots", "--out", str(tmp_path)]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0
    assert f"{3.6 * search.speed:.3f} km/h" in out and "no path" in out
    assert (tmp_path / "figures" / "fastest.png").is_file()
    assert main(["fastest", "--step-lengths", "0.5,x"]) == 2
