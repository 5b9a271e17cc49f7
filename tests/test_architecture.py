"""The house's floors, read from the code: no import cycle, no private name imported across
modules, and the registries that name the solver's choices agree with the options.

The import graph is drawn here with :mod:`ast` from every ``import`` of the package, at module
level and inside functions (so an import moved into a function does not hide a tie). An edge
between a package and its own submodule is no cycle (a package re-exports its parts).
docs/architecture.md describes the floors this test keeps.
"""

from __future__ import annotations

import ast
import pathlib
import sys

import pytest

import topp_human
from topp_human.solver import engines, options, problem, strategies

PACKAGE = "topp_human"
ROOT = pathlib.Path(topp_human.__file__).resolve().parent


def _modules() -> dict[str, pathlib.Path]:
    """Dotted module name to file, for every module of the package."""
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = [PACKAGE, *path.relative_to(ROOT).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _target(module: str, node: ast.ImportFrom, is_package: bool) -> str:
    """The absolute module name of ``from ... import`` in ``module``."""
    if node.level == 0:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def import_graph() -> tuple[dict[str, set[str]], list[str]]:
    """``(edges, private)``: the modules each module imports, and every ``from m import _x``
    of a private name of another module (as ``"importer imports m._x"``)."""
    mods = _modules()
    edges: dict[str, set[str]] = {}
    private: list[str] = []
    for name, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        is_package = path.name == "__init__.py"
        out: set[str] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                target = _target(name, node, is_package)
                if not target.startswith(PACKAGE):
                    continue
                for alias in node.names:
                    full = f"{target}.{alias.name}"
                    if full in mods:
                        out.add(full)
                    elif target in mods:
                        out.add(target)
                        private_name = alias.name.startswith("_") and not alias.name.startswith(
                            "__"
                        )
                        if private_name and target != name:
                            private.append(f"{name} imports {target}.{alias.name}")
            elif isinstance(node, ast.Import):
                out.update(a.name for a in node.names if a.name in mods)
        out.discard(name)
        edges[name] = out
    return edges, private


def _related(a: str, b: str) -> bool:
    """A package and one of its own submodules."""
    return a.startswith(b + ".") or b.startswith(a + ".")


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = 0
    for root in edges:
        if root in index:
            continue
        work = [(root, iter(sorted(edges[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            for w in children:
                if _related(v, w) or w not in edges:
                    continue
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(edges[w]))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[v])
                if low[v] == index[v]:
                    component = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        component.append(w)
                        if w == v:
                            break
                    if len(component) > 1:
                        out.append(sorted(component))
    return out


def test_the_cycle_finder_finds_a_cycle():
    """The checker itself: a cycle of three and a package's own submodule (no cycle)."""
    edges = {"p.a": {"p.b"}, "p.b": {"p.c"}, "p.c": {"p.a"}, "p": {"p.d"}, "p.d": {"p"}}
    assert cycles(edges) == [["p.a", "p.b", "p.c"]]
    assert cycles({"p.a": {"p.b"}, "p.b": set()}) == []


def test_the_package_has_no_import_cycle():
    edges, _ = import_graph()
    assert len(edges) > 50  # the whole package was read
    assert cycles(edges) == []


def test_no_private_name_is_imported_across_modules():
    _, private = import_graph()
    assert private == []


@pytest.mark.parametrize(
    ("low", "high"),
    [
        ("topp_human.solver.problem", "topp_human.api"),
        ("topp_human.solver.engines", "topp_human.solver.problem"),
        ("topp_human.solver.options", "topp_human.solver.problem"),
        ("topp_human.solver.strategies", "topp_human.result"),
        ("topp_human.solver.diagnosis", "topp_human.api"),
        ("topp_human.solver.search", "topp_human.api"),
        ("topp_human.multipliers", "topp_human.api"),
        ("topp_human.replay", "topp_human.result"),
        ("topp_human.solver.batch", "topp_human.api"),
        ("topp_human.result", "topp_human.api"),
        ("topp_human.api", "topp_human.required"),
        ("topp_human.subject", "topp_human.constraints"),
        # the study layer: the runner is the floor of both studies, which stand side by side
        ("topp_human.studies.runner", "topp_human.studies.variants"),
        ("topp_human.studies.runner", "topp_human.studies.monte_carlo"),
        ("topp_human.studies.variants", "topp_human.studies.monte_carlo"),
        ("topp_human.studies.monte_carlo", "topp_human.studies.variants"),
        ("topp_human.solver.batch", "topp_human.studies.monte_carlo"),
        ("topp_human.studies.runner", "topp_human.cli"),
        ("topp_human.studies.variants", "topp_human.cli"),
        ("topp_human.studies.monte_carlo", "topp_human.cli"),
    ],
)
def test_a_floor_does_not_climb(low, high):
    """What the floors of docs/architecture.md promise: nothing reaches ``high`` from ``low``."""
    edges, _ = import_graph()
    seen, todo = set(), [low]
    while todo:
        m = todo.pop()
        for w in edges.get(m, ()):
            if w not in seen and not _related(m, w):
                seen.add(w)
                todo.append(w)
    assert high not in seen


def _reached_from_package(edges, package: str, at_least: int) -> set[str]:
    """Every module reached from ``package`` and its modules (themselves included); checks
    that at least ``at_least`` of them were read, so that the walk is not vacuous."""
    start = [m for m in edges if m == package or m.startswith(package + ".")]
    assert len(start) >= at_least  # the package and its modules were read
    seen, todo = set(start), list(start)
    while todo:
        for w in edges.get(todo.pop(), ()):
            if w not in seen:
                seen.add(w)
                todo.append(w)
    return seen


def test_the_solver_never_reaches_the_result_or_the_front_desk():
    """The solver returns a solution and the API layer builds the Result (docs/architecture.md):
    no module of ``solver`` reaches ``result``, ``api`` or a module above them."""
    edges, _ = import_graph()
    seen = _reached_from_package(edges, "topp_human.solver", 15)
    above = {"topp_human.result", "topp_human.api", "topp_human.required", "topp_human.report"}
    assert sorted(seen & above) == []
    # the walk is not vacuous: the front desk does reach the solver and the result
    assert {"topp_human.result", "topp_human.solver.strategies"} <= edges["topp_human.api"]


def test_the_dynamics_never_reach_the_path():
    """The dynamics sit below the path (docs/architecture.md, the domain floor): a phase's
    :class:`~topp_human.dynamics.phases.PhaseSpec` is the dynamics', the path's phase table
    builds it, and no module of ``dynamics`` reaches a module of ``path``."""
    edges, _ = import_graph()
    seen = _reached_from_package(edges, "topp_human.dynamics", 4)
    assert [m for m in seen if m == "topp_human.path" or m.startswith("topp_human.path.")] == []


def test_the_registries_name_the_options_choices():
    """Every engine and fixed point that SolveOptions accepts has its entry, and no other:
    the engines are one registry (solver.engines), which the problem and the options read."""
    assert set(problem.ENGINES) == set(options.ENGINES)
    assert problem.ENGINES is engines.ENGINES and options.ENGINES is engines.ENGINE_NAMES
    assert options.OPTIONS["engine"].choices is engines.ENGINE_NAMES
    assert set(strategies.FIXED_POINTS) == set(options.FIXED_POINTS)


#: Packages whose import is kept inside the functions that use them: optional extras
#: (``plot``, ``studies`` in pyproject.toml) and core dependencies that would make
#: ``import topp_human`` noticeably slower (measured with ``python -X importtime``: toppra
#: ~0.9 s, scipy.stats ~0.4 s, qpsolvers ~40 ms, osqp ~25 ms, against ~1-2 s for the package).
#: A name is a top-level package, or a dotted module for a package whose other parts are
#: imported at module top (scipy).
LAZY = {
    "matplotlib", "dask", "distributed", "pyarrow", "pandas", "tqdm",  # optional extras
    "toppra", "qpsolvers", "osqp", "scipy.stats",  # core, but slow to import
}  # fmt: skip

#: Imports left inside a function on purpose, ``(module, imported module)``, each with its
#: reason. Nothing else of the package, and no standard-library module, may be imported in a
#: function: the ties of a file stay in its header, where the import graph's readers see them.
ALLOWED: set = set()  # (module, imported module) pairs allowed inside a function, each commented


def function_imports(module: str, source: str, is_package: bool = False) -> list[str]:
    """The modules imported inside the functions of ``source`` (absolute names; a relative
    ``from . import x`` resolved against ``module``)."""
    out = []
    for fn in ast.walk(ast.parse(source)):
        if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        for node in ast.walk(fn):
            if isinstance(node, ast.Import):
                out.extend(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                out.append(_target(module, node, is_package))
    return out


def _lazy(name: str) -> bool:
    return any(name == lazy or name.startswith(lazy + ".") for lazy in LAZY)


def _allowed(module: str, name: str) -> bool:
    return any(module == m and (name == a or name.startswith(a + ".")) for m, a in ALLOWED)


def test_the_function_import_finder_finds_them():
    """The checker itself: imports at any depth in a function, none at module level."""
    source = (
        "import os\nfrom . import a\n"
        "def f():\n    import json\n    if 1:\n        from .b import c\n"
        "class K:\n    def m(self):\n        from ..d import e\n"
    )
    assert function_imports("p.q.r", source) == ["json", "p.q.b", "p.d"]


def test_imports_sit_at_module_top():
    """Inside a function only the heavy optional packages of :data:`LAZY` are imported (and
    the commented :data:`ALLOWED`): no module of the package, no standard library, and no
    core dependency that costs nothing to import (numpy, scipy.optimize, daqp, clarabel)."""
    misplaced = []
    for name, path in _modules().items():
        source = path.read_text(encoding="utf-8")
        for target in function_imports(name, source, path.name == "__init__.py"):
            if _lazy(target) or _allowed(name, target):
                continue
            misplaced.append(f"{name} imports {target} inside a function")
    assert misplaced == []


def test_the_allowed_function_imports_are_still_there():
    """An entry of :data:`ALLOWED` that no longer applies is removed, not kept as a loophole."""
    found = {
        (name, target)
        for name, path in _modules().items()
        for target in function_imports(name, path.read_text(encoding="utf-8"))
    }
    stale = [
        (module, allowed)
        for module, allowed in ALLOWED
        if not any(m == module and (t == allowed or t.startswith(allowed + ".")) for m, t in found)
    ]
    assert stale == []


def test_the_lazy_packages_are_not_stdlib_or_ours():
    """:data:`LAZY` names third-party packages only (so it cannot excuse a stdlib import)."""
    for name in LAZY:
        assert name.split(".")[0] not in sys.stdlib_module_names
        assert not name.startswith(PACKAGE)


def test_the_floor_walk_sees_the_study_modules():
    """The study rules above are not vacuous: the modules exist, and the walk that checks them
    reaches what they do import (the runner from both studies, the solver from the runner)."""
    edges, _ = import_graph()
    for name in ("runner", "variants", "monte_carlo"):
        assert f"topp_human.studies.{name}" in edges
    assert "topp_human.studies.runner" in edges["topp_human.studies.variants"]
    assert "topp_human.studies.runner" in edges["topp_human.studies.monte_carlo"]
    assert "topp_human.api" in edges["topp_human.studies.runner"]
    # a study reaching a sibling through the package's __init__ would hide from the walk (it
    # skips a package's edges to its own modules): the modules import each other directly
    for name in ("runner", "variants", "monte_carlo"):
        assert "topp_human.studies" not in edges[f"topp_human.studies.{name}"]


def test_nothing_imports_the_deprecated_study_modules():
    """``topp_human.population`` and ``topp_human.runner`` are kept for users only (they warn):
    no module of the package imports them."""
    edges, _ = import_graph()
    deprecated = {"topp_human.population", "topp_human.runner"}
    assert deprecated <= set(edges)
    users = sorted(m for m, out in edges.items() if out & deprecated)
    assert users == []
