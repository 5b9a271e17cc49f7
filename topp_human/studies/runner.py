"""The study runner: the public floor under the studies of :mod:`topp_human.studies`
(:mod:`~topp_human.studies.variants` and :mod:`~topp_human.studies.monte_carlo`).

- :class:`StudyTable`: the outcome of a study, one record per variant (its text, CSV, DataFrame
  and pickle forms), with the :data:`RESULT_COLUMNS` every study shares;
- :func:`solve_record`: one variant solved into its record (a step, or the verdict of an
  :class:`~topp_human.InfeasibleError`: status, phase, s, binding, factors needed);
- :func:`run`: all variants of a study, in parallel processes, with a progress bar
  (:func:`progress_bar`);
- the checks and helpers every study shares: :func:`check_options`, :func:`as_subject`,
  :func:`subject_spec`, :func:`bottleneck`, :func:`relative`, :func:`table`.
"""

from __future__ import annotations

import csv
import inspect
import logging
import math
import os
import pathlib
import pickle
import sys
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

import numpy as np

from ..api import solve
from ..errors import ConfigError, InfeasibleError, ToppHumanError
from ..subject import Subject

logger = logging.getLogger(__name__)

__all__ = [
    "RESULT_COLUMNS",
    "StudyTable",
    "as_subject",
    "bottleneck",
    "check_options",
    "progress_bar",
    "relative",
    "resolve_jobs",
    "run",
    "run_variant",
    "solve_parameters",
    "solve_record",
    "subject_spec",
    "table",
]


#: Result columns shared by every study (after the study's own columns).
RESULT_COLUMNS = (
    "speed [m/s]",
    "speed [km/h]",
    "step time [s]",
    "grid error [-]",
    "change [%]",
    "status",
    "phase",
    "s [-]",
    "binding",
    "strength needed [-]",
    "friction needed [-]",
    "reason",
)


@dataclass(frozen=True)
class StudyTable:
    """The outcome of a study: one record per variant, in the study's order.

    Attributes
    ----------
    name : str
        The study's name (a key of :data:`STUDIES`).
    columns : tuple of str
        Column names, with their unit in brackets where they have one (``"speed [m/s]"``).
        Every record has exactly these keys.
    records : list of dict
        One dict per variant. Result columns: ``speed [m/s]``, ``speed [km/h]``,
        ``step time [s]`` (``None`` without a step); ``change [%]``, the speed change relative
        to the study's reference variant (``None`` when either has no step); ``status``
        (``"ok"``, ``"infeasible"`` (proven), ``"no step found"`` (not proven) or the
        error's class name); ``phase``, ``s [-]``: the
        bottleneck (of an infeasible variant, from the error; of a feasible one, where ṡ is
        lowest); ``binding``: the binding constraints (of an infeasible variant, at its
        bottleneck; of a feasible one, the three that bind longest, with their share of the
        step time); ``strength needed [-]``, ``friction needed [-]``: of an infeasible variant,
        the smallest uniform strength factor and friction coefficient with a step, when the
        solve searched them (``explain=True``, the default of :func:`topp_human.solve`; pass
        ``explain=False`` for a faster study); ``reason``: the error message, or ``""``.
    settings : dict
        The solve options common to all variants and the subject (for the record).
    """

    name: str
    columns: tuple
    records: list
    settings: dict = field(default_factory=dict)

    def to_text(self, max_width: int = 44) -> str:
        """The table as aligned text (floats to 4 significant digits, ``-`` for None).

        Parameters
        ----------
        max_width : int, default 44
            Cells longer than this are cut (the full text stays in :attr:`records`).

        Returns
        -------
        str
        """
        cells = [[_cell(r.get(c), max_width) for c in self.columns] for r in self.records]
        widths = [
            max([len(c)] + [len(row[k]) for row in cells]) for k, c in enumerate(self.columns)
        ]
        lines = [
            "  ".join(c.ljust(w) for c, w in zip(self.columns, widths, strict=True)).rstrip(),
            "  ".join("-" * w for w in widths),
        ]
        for row in cells:
            lines.append(
                "  ".join(
                    (v.rjust(w) if _is_number_cell(v) else v.ljust(w))
                    for v, w in zip(row, widths, strict=True)
                ).rstrip()
            )
        return f"{self.name}\n" + "\n".join(lines)

    def to_csv(self, path) -> pathlib.Path:
        """Write the records as CSV (header = :attr:`columns`, empty cell for None).

        Parameters
        ----------
        path : str or path-like

        Returns
        -------
        pathlib.Path
            The file written.
        """
        path = pathlib.Path(path)
        with path.open("w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(self.columns)
            for r in self.records:
                writer.writerow(["" if r.get(c) is None else r.get(c) for c in self.columns])
        return path

    def to_dataframe(self):
        """The records as a pandas DataFrame (columns in :attr:`columns` order).

        Raises
        ------
        ConfigError
            If pandas is not installed (``pip install "topp-human[studies]"``).
        """
        try:
            import pandas as pd
        except ImportError as exc:
            raise ConfigError(
                'StudyTable.to_dataframe needs pandas: pip install "topp-human[studies]" '
                "(or use .records, .to_text(), .to_csv())"
            ) from exc
        return pd.DataFrame.from_records(self.records, columns=list(self.columns))

    def __str__(self) -> str:
        return self.to_text()


def _is_number_cell(v: str) -> bool:
    try:
        float(v)
    except ValueError:
        return False
    return True


def _cell(v, max_width: int) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return f"{v:.4g}" if math.isfinite(v) else str(v)
    text = str(v)
    return text if len(text) <= max_width else text[: max_width - 1] + "…"


def subject_spec(subject) -> dict:
    """Constructor arguments of a Subject (Subjects hold mapping proxies, which do not pickle)."""
    return dict(
        mass=subject.mass,
        height=subject.height,
        sex=subject.sex,
        age_group=subject.age_group,
        strength_scale=None if subject.strength_scale is None else dict(subject.strength_scale),
        foot=subject.foot_geometry,
        toe_limits=subject.toe_limits,
        strength_calibration=subject.strength_calibration,
        prosthesis=subject.prosthesis or None,
        body=subject.body,
        eccentric=subject.eccentric,
    )


def solve_parameters() -> tuple[str, ...]:
    return tuple(p for p in inspect.signature(solve).parameters if p != "subject")


def check_options(study: str, solve_options: dict, reserved: Sequence[str] = ()) -> None:
    """Check a study's common solve options before any solve.

    Parameters
    ----------
    study : str
        The study's name, for the messages.
    solve_options : dict
        Keyword arguments for :func:`topp_human.solve` (every name must be one of its
        parameters but ``subject``).
    reserved : sequence of str, optional
        Options the study varies itself, which cannot be common ones (``"friction"`` in the
        friction study).

    Raises
    ------
    ConfigError
        On an unknown option (the valid ones listed) or a reserved one.
    """
    valid = solve_parameters()
    unknown = sorted(set(solve_options) - set(valid))
    if unknown:
        raise ConfigError(
            f"{study}: unknown solve option(s) {unknown}; valid: {list(valid)} "
            "(and n_jobs, progress)."
        )
    clash = sorted(set(solve_options) & set(reserved))
    if clash:
        raise ConfigError(
            f"{study}: {clash[0]} = {solve_options[clash[0]]!r} cannot be a common option, it is "
            f"what the study varies; pass the study's own argument instead (see help({study}))."
        )


def bottleneck(result) -> tuple[str, float, str]:
    """Where ṡ is lowest (phase, s) and the three constraints binding longest over the step."""
    top = list(result.step_saturation().items())[:3]
    text = ", ".join(f"{k} {100 * v:.0f}%" for k, v in top)
    i = int(np.argmin(result.sdot))
    s = float(result.s[i])
    phase = next((n for n, a, b in result.phases if a <= s <= b), result.phases[-1][0])
    return phase, s, text


def run_variant(task: tuple[dict, dict, dict]) -> dict:
    """Solve one variant; a record of its labels and outcome (runs in a worker process)."""
    return solve_record(task)[0]


def solve_record(task: tuple[dict, dict, dict]):
    """``(record, result)`` of one variant (result None without a step)."""
    labels, spec, options = task
    record = dict(labels)
    record.update({c: None for c in RESULT_COLUMNS})
    record["reason"] = ""
    result = None
    try:
        result = solve(Subject(**spec), **options)
    except ConfigError:
        raise
    except InfeasibleError as exc:
        record["status"] = "infeasible" if exc.proven else "no step found"
        record["phase"] = exc.phase
        record["s [-]"] = None if exc.s is None else float(exc.s)
        record["binding"] = ", ".join(exc.binding) if exc.binding else None
        record["strength needed [-]"] = exc.strength_scale
        record["friction needed [-]"] = exc.friction_required
        record["reason"] = str(exc)
        return record, None
    except ToppHumanError as exc:
        record["status"] = type(exc).__name__
        record["reason"] = str(exc)
        return record, None
    record["status"] = "ok"
    record["speed [m/s]"] = float(result.average_speed)
    record["speed [km/h]"] = 3.6 * float(result.average_speed)
    record["step time [s]"] = float(result.step_time)
    record["grid error [-]"] = result.grid_error
    record["phase"], record["s [-]"], record["binding"] = bottleneck(result)
    return record, result


def resolve_jobs(n_jobs, n_tasks: int) -> int:
    if n_jobs is None:
        n_jobs = os.cpu_count() or 1
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs < 1:
        raise ConfigError(
            f"n_jobs = {n_jobs!r} must be a positive integer (1 = in this process) or None "
            "(one process per CPU)."
        )
    return max(1, min(n_jobs, n_tasks))


def progress_bar(progress, total: int, desc: str):
    """A tqdm bar, or None (not asked for, not a terminal, or tqdm not installed)."""
    if progress is None:
        progress = bool(getattr(sys.stderr, "isatty", lambda: False)())
    if progress not in (True, False):
        raise ConfigError(f"progress = {progress!r} must be True, False or None (auto).")
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        logger.debug("tqdm is not installed: no progress bar")
        return None
    return tqdm(total=total, desc=desc, unit="solve", file=sys.stderr)


def run(name: str, tasks: list, n_jobs, progress, worker=run_variant) -> list[dict]:
    """Records of all tasks, in order; parallel unless ``n_jobs`` resolves to 1. ``worker``
    turns a task into its record (a module-level function, so that it pickles)."""
    jobs = resolve_jobs(n_jobs, len(tasks))
    bar = progress_bar(progress, len(tasks), name)
    if jobs > 1:
        try:
            pickle.dumps(tasks)
        except Exception as exc:  # e.g. a pattern object that does not pickle
            logger.warning("%s: options do not pickle (%s); running in this process", name, exc)
            jobs = 1
    logger.info("study %s: %d variants on %d process(es)", name, len(tasks), jobs)
    records: list = [None] * len(tasks)
    try:
        if jobs == 1:
            for i, task in enumerate(tasks):
                records[i] = worker(task)
                if bar is not None:
                    bar.update(1)
        else:
            with ProcessPoolExecutor(max_workers=jobs) as pool:
                futures = {pool.submit(worker, t): i for i, t in enumerate(tasks)}
                for fut in as_completed(futures):
                    records[futures[fut]] = fut.result()
                    if bar is not None:
                        bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return records


def relative(records: list[dict], reference: int | None) -> None:
    """Fill ``change [%]`` relative to ``records[reference]``."""
    if reference is None:
        return
    ref = records[reference]["speed [m/s]"]
    for r in records:
        v = r["speed [m/s]"]
        r["change [%]"] = None if v is None or ref is None else 100.0 * (v / ref - 1.0)


def table(name, own_columns, records, subject, solve_options) -> StudyTable:
    """The study's :class:`StudyTable`: its own columns, then :data:`RESULT_COLUMNS`.

    Parameters
    ----------
    name : str
    own_columns : sequence of str
        The labels of the study's tasks, with their units (``"mass [kg]"``).
    records : list of dict
        One per task (:func:`run`), in order.
    subject : Subject
        The study's subject, recorded in ``settings["subject"]`` (:func:`subject_spec`).
    solve_options : dict
        The common solve options, recorded in ``settings``.

    Returns
    -------
    StudyTable
    """
    settings = {"subject": subject_spec(subject), **solve_options}
    return StudyTable(name, tuple(own_columns) + RESULT_COLUMNS, records, settings)


def as_subject(subject):
    """The study's subject: ``subject``, or :meth:`Subject.default` for None.

    Raises
    ------
    ConfigError
        If ``subject`` is neither a :class:`~topp_human.Subject` nor None.
    """
    if subject is None:
        return Subject.default()
    if not isinstance(subject, Subject):
        raise ConfigError(f"subject = {subject!r} must be a topp_human.Subject or None.")
    return subject
