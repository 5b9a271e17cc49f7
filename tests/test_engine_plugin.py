"""An engine as a plug-in: one function, registered by name, and ``solve``, the TOML
configuration and the command line select it (docs/architecture.md, "An engine").

The engine below, ``whole_step_lp``, is the whole of such a plug-in. It finds the periodic
ṡ(0)² = ṡ(1)² = v in another way than ``"toppra"``: as the optimum of one linear program over
the whole step (every stage's rows, the states linked by x_{i+1} = x_i + 2 Δ_i u_i, x_0 = x_N,
maximise x_0), where ``"toppra"`` brackets v by forward passes and closes the bracket by
regula falsi (:func:`~topp_human.solver.passes.periodic_profile`). Why the LP's optimum is the
same v: the periodic profiles form a convex polytope in the stacked stage variables, so the
periodic-feasible v are an interval, and its largest point is the time-optimal start (the
greedy profile is pointwise highest for a fixed v; see periodic_profile). The profile is then
the greedy pass inside the controllable sets of the terminal set {v}, as for ``"toppra"``.
Without periodicity the LP's largest x_0 is the top of the free controllable set K_0.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.sparse import block_diag, coo_matrix, csr_matrix, hstack

import topp_human as th
from topp_human.cli import EXIT_INPUT, EXIT_OK, main
from topp_human.config import config_from_dict
from topp_human.errors import ConfigError, NoStep, SolverError, Verdict
from topp_human.solver.backends import LP_BOX
from topp_human.solver.engines import (
    BUILTIN_ENGINES,
    ENGINE_NAMES,
    ENGINES,
    available_engines,
    get_engine,
    register_engine,
    toppra_engine,
    unregister_engine,
)
from topp_human.solver.options import OPTIONS, SolveOptions
from topp_human.solver.passes import X_CAP, controllable_sets, forward_pass, relaxed_h

NAME = "whole_step_lp"

#: A solve small enough for a test: one grid of 80 stages (no refinement), the default
#: Anderson limits (so the velocity fixed point runs, a handful of engine calls per solve).
FAST = dict(n_grid=80, grid_tolerance=None, explain=False)

#: Agreement of the speeds [-, relative]. The two engines' v differ by the LP's and the
#: periodic search's tolerances (HiGHS's simplex: a vertex, to rounding; the regula falsi:
#: rtol 1e-10); measured: v at the first reference of the default step on 100 stages, 7e-16
#: apart; the speeds of FAST, equal to the last bit periodic, 6e-11 apart without periodicity
#: (the free start K_0's top, by the LP and by the backward pass). Every later step of a solve
#: (the fixed point's windows, the result) is the same code on nearly the same v; allowed 1e-8,
#: far below the 1e-6 of the fixed point's tolerance that a wrong v would show at least.
SPEED_RTOL = 1e-8


def largest_start(stages, periodic: bool) -> float:
    """The largest ṡ(0)² [1/s²] of any admissible profile over ``stages`` (with ṡ(1)² = ṡ(0)²
    if ``periodic``), as one LP in the stacked stage variables ``[y_0, ..., y_{N-1}, x_N]``.

    Rows ``G_i y_i <= h_i`` (relaxed by ROW_TOL, as the passes relax them), links
    ``x_{i+1} = x_i + 2 Δ_i u_i`` (the next stage's x, x_N last), 0 <= x <= X_CAP, every other
    variable in the stage LPs' box. Raises NoStep when the LP is infeasible.
    """
    n = len(stages.G)
    sizes = np.array([G.shape[1] for G in stages.G])
    start = np.concatenate([[0], np.cumsum(sizes)])  # first column of each stage
    nz = int(start[-1]) + 1
    x_cols = start[:-1] + 1
    rows = sum(G.shape[0] for G in stages.G)
    A_ub = hstack([block_diag(stages.G), csr_matrix((rows, 1))]).tocsr()
    b_ub = np.concatenate([relaxed_h(stages, i) for i in range(n)])
    next_x = np.append(x_cols[1:], nz - 1)
    r = np.repeat(np.arange(n), 3)
    c = np.column_stack([next_x, x_cols, start[:-1]]).ravel()
    v = np.column_stack([np.ones(n), -np.ones(n), -2.0 * stages.delta]).ravel()
    if periodic:
        r, c, v = np.append(r, [n, n]), np.append(c, [1, nz - 1]), np.append(v, [1.0, -1.0])
    A_eq = coo_matrix((v, (r, c)), shape=(n + int(periodic), nz))
    bounds = np.tile([-LP_BOX, LP_BOX], (nz, 1))
    bounds[np.append(x_cols, nz - 1)] = (0.0, X_CAP)
    cost = np.zeros(nz)
    cost[1] = -1.0  # maximise x_0
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=np.zeros(A_eq.shape[0]),
                  bounds=bounds, method="highs")  # fmt: skip
    if res.status == 2:
        raise NoStep(Verdict("no admissible motion through the step: the whole-step LP is "
                             "infeasible"))  # fmt: skip
    if res.status != 0:
        raise SolverError(f"the whole-step LP gave no verdict: {res.message}")
    return float(res.x[1])


def whole_step_lp(problem, stages, v_guess=None):
    """The plug-in engine: v from :func:`largest_start`, then the greedy pass inside the
    controllable sets of {v} (periodic) or of the free terminal set. ``v_guess`` is not used.
    """
    periodic = problem.periodic
    v = largest_start(stages, periodic)
    terminal = (v * (1 - 1e-9), v * (1 + 1e-9)) if periodic else (0.0, X_CAP)
    K, fail = controllable_sets(stages, terminal, problem.backend)
    if fail is not None:
        raise NoStep(Verdict(f"ṡ(0)² = {v:.6g} /s² is not controllable to the end of the step"))
    x0 = min(max(v, K[0, 0]), K[0, 1])
    prof = forward_pass(stages, x0, K, problem.backend)
    return prof, K, prof.x[0]


@pytest.fixture(scope="module")
def registered():
    """The plug-in registered for this module's tests, and removed after them."""
    register_engine(NAME, whole_step_lp)
    yield NAME
    unregister_engine(NAME)
    assert NAME not in ENGINES  # the other test modules see the built-in engines only


@pytest.fixture(scope="module")
def reference():
    return th.solve(**FAST)


def test_a_registered_engine_is_an_option_everywhere(registered):
    """The registry is the one list of engines: SolveOptions, the option schema and the TOML
    validation read it."""
    assert available_engines() == (*BUILTIN_ENGINES, NAME)
    assert tuple(ENGINE_NAMES) == available_engines() and NAME in ENGINE_NAMES
    assert get_engine(NAME) is whole_step_lp and ENGINES[NAME] is whole_step_lp
    assert NAME in OPTIONS["engine"].choices
    assert SolveOptions(engine=NAME).engine == NAME
    assert config_from_dict({"run": {"engine": NAME}}).solve_options["engine"] == NAME


@pytest.mark.parametrize("periodic", [True, False])
def test_a_registered_engine_solves_as_toppra(registered, periodic):
    """``solve(engine=NAME)`` runs the plug-in and gives the speed of ``"toppra"``."""
    calls = []

    def counting(problem, stages, v_guess=None):
        calls.append(v_guess)
        return whole_step_lp(problem, stages, v_guess)

    a = th.solve(periodic=periodic, **FAST)
    register_engine(NAME, counting, replace=True)
    try:
        b = th.solve(engine=NAME, periodic=periodic, **FAST)
    finally:
        register_engine(NAME, whole_step_lp, replace=True)
    assert calls  # the solve went through the plug-in
    assert b.settings["engine"] == NAME and a.settings["engine"] == "toppra"
    assert b.average_speed == pytest.approx(a.average_speed, rel=SPEED_RTOL)
    assert b.step_time == pytest.approx(a.step_time, rel=SPEED_RTOL)
    assert b.iterations == a.iterations
    b.verify()  # the plug-in's step passes the dense re-check of every family


def test_a_registered_engine_is_a_toml_key(registered, reference):
    """``[run] engine = NAME`` solves with the plug-in, at the speed of ``"toppra"``."""
    cfg = config_from_dict({"run": {"engine": NAME, "n_grid": 80, "grid_tolerance": False}})
    r = cfg.solve(explain=False)
    assert r.settings["engine"] == NAME
    assert r.average_speed == pytest.approx(reference.average_speed, rel=SPEED_RTOL)


def test_a_registered_engine_is_a_command_line_choice(registered, reference, tmp_path, capsys):
    """``--engine NAME`` solves with the plug-in; an unregistered name exits with 2 and the
    message lists the registered ones."""
    argv = ["solve", "--engine", NAME, "--n-grid", "80", "--grid-tolerance", "off",
            "--export", "json", "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == EXIT_OK
    doc = json.loads((tmp_path / "result.json").read_text())
    assert doc["inputs"]["settings"]["engine"] == NAME
    speed = doc["scalars"]["average_speed"]
    assert speed == pytest.approx(reference.average_speed, rel=SPEED_RTOL)
    capsys.readouterr()
    assert main(["solve", "--engine", "whole_step_pl"]) == EXIT_INPUT
    err = capsys.readouterr().err
    assert f"did you mean '{NAME}'" in err and "'toppra', 'socp', 'whole_step_lp'" in err


def test_an_unregistered_engine_is_refused_again():
    """After :func:`unregister_engine` the name is no option anywhere."""
    register_engine("scratch_engine", toppra_engine)
    assert SolveOptions(engine="scratch_engine").engine == "scratch_engine"
    unregister_engine("scratch_engine")
    assert "scratch_engine" not in ENGINE_NAMES
    with pytest.raises(ConfigError, match="registered engines"):
        SolveOptions(engine="scratch_engine")
    with pytest.raises(ConfigError, match="run.engine"):
        config_from_dict({"run": {"engine": "scratch_engine"}})
    with pytest.raises(ConfigError, match="not a registered engine"):
        get_engine("scratch_engine")


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (lambda: register_engine("toppra", toppra_engine), "already registered"),
        (lambda: register_engine("my engine", toppra_engine), "identifier"),
        (lambda: register_engine(3, toppra_engine), "identifier"),
        (lambda: register_engine("mine", "toppra"), "not callable"),
        (lambda: unregister_engine("toppra"), "built-in"),
        (lambda: unregister_engine("no_such_engine"), "no engine named"),
    ],
)
def test_the_registry_explains_bad_calls(call, needle):
    """Errors as :func:`~topp_human.solver.backends.register_backend`'s: a bad name, a taken
    one without ``replace``, and here also an engine that is not callable."""
    before = dict(ENGINES)
    with pytest.raises(ConfigError, match=needle):
        call()
    assert dict(ENGINES) == before  # a refused call changes nothing


def test_replace_swaps_a_builtin_and_back():
    original = get_engine("toppra")
    register_engine("toppra", whole_step_lp, replace=True)
    try:
        assert get_engine("toppra") is whole_step_lp
    finally:
        register_engine("toppra", original, replace=True)
    assert get_engine("toppra") is toppra_engine
