"""One self-contained HTML page of a solved step: ``Result.report(path)``, ``solve --report``.

The page holds, in order: the summary (speed, step time, phases, grid error), the step beside
the paper's reported results (:func:`topp_human.paper.comparison_rows`), the path's fidelity to
its pattern (:meth:`~topp_human.path.StepPath.fidelity`), the recorded walk replayed on the
model against the trial (:func:`topp_human.replay`), the saturation of every constraint, the
sensitivities of the speed (:func:`topp_human.sensitivity`), every figure of
:mod:`topp_human.plots` as inline SVG (:data:`FIGURES`) and the inputs and package versions.

The file needs nothing else: no script, no style sheet, no image file, no network. Every
text that comes from the result or the inputs is escaped (:func:`html.escape`). matplotlib
(the ``plot`` extra) is imported only when the figures are drawn.
"""

from __future__ import annotations

import html
import io
import json
import logging
import re
from pathlib import Path

from . import plots
from .errors import ConfigError, ToppHumanError
from .export import jsonable, package_versions, subject_record
from .multipliers import sensitivity as _sensitivity
from .paper import comparison_rows
from .replay import replay as _replay

logger = logging.getLogger(__name__)

__all__ = ["FIGURES", "figure_svgs", "write_report", "report_html"]

#: The figures of the page, in order: (name, caption). ``sensitivity`` and ``replay`` are drawn
#: only when those sections are (``write_report(..., sensitivity=False)`` leaves it out).
FIGURES = (
    ("phase_plane", "Phase plane: ṡ(s), the maximum velocity curve and the switch points "
                    "(the paper's Fig. 7)."),
    ("torques_hip", "Hip torques of both legs against their limits (Fig. 8)."),
    ("torques_knee", "Knee torques against their limits (Fig. 9)."),
    ("torques_ankle", "Ankle torques against their limits (Fig. 10)."),
    ("torques_toe", "Toe torques against their limits (Fig. 11)."),
    ("zmp", "Zero-moment point and the support's contact points (Fig. 12)."),
    ("friction_use", "|F_x| / F_z of each foot against the friction coefficient (Fig. 13)."),
    ("saturation", "Share of each phase each constraint binds (Fig. 14)."),
    ("stick_figure", "Stick figures of the step."),
    ("replay", "The recorded walk replayed on the model, against the trial's force plate and "
               "Winter 1991's moments."),
    ("sensitivity", "d(speed) / d(ln capacity) of each capacity, by phase."),
)  # fmt: skip

_CSS = """
body { font-family: sans-serif; max-width: 72em; margin: 1em auto; padding: 0 1em;
       color: #111; background: #fff; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.6em; text-align: left; vertical-align: top; }
th { background: #eef; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
pre { background: #f6f6f6; padding: 0.6em; overflow-x: auto; font-size: 0.85em; }
figure { margin: 1em 0; } figure svg { max-width: 100%; height: auto; }
figcaption { font-size: 0.9em; color: #333; }
.speed { font-size: 1.3em; font-weight: bold; }
"""


def _e(x) -> str:
    return html.escape(str(x), quote=True)


def _table(head, rows, numeric=()) -> str:
    out = ["<table>", "<tr>" + "".join(f"<th>{_e(h)}</th>" for h in head) + "</tr>"]
    for row in rows:
        cells = [
            f'<td class="num">{_e(c)}</td>' if k in numeric else f"<td>{_e(c)}</td>"
            for k, c in enumerate(row)
        ]
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _pre(text) -> str:
    return f"<pre>{_e(text)}</pre>"


def _svg_text(fig, prefix: str) -> str:
    """A matplotlib figure as an ``<svg>`` element to inline, its ids prefixed (so that the
    clip paths and glyphs of two figures on one page cannot collide)."""
    buf = io.StringIO()
    fig.savefig(buf, format="svg")
    text = buf.getvalue()
    text = text[text.index("<svg") :]  # drop the XML declaration and the DOCTYPE
    text = re.sub(r"<metadata>.*?</metadata>", "", text, flags=re.S)
    text = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{prefix}{m.group(1)}"', text)
    text = re.sub(r"url\(#([^)]+)\)", lambda m: f"url(#{prefix}{m.group(1)})", text)
    text = re.sub(r'href="#([^"]+)"', lambda m: f'href="#{prefix}{m.group(1)}"', text)
    return text


def figure_svgs(result, *, rep=None, sens=None) -> dict:
    """Every figure of the page as SVG text (matplotlib, the ``plot`` extra).

    Parameters
    ----------
    result : Result
    rep : Replay, optional
        The replay to draw (``replay`` figure); left out when None.
    sens : Sensitivity, optional
        The sensitivities to draw (``sensitivity`` figure); left out when None.

    Returns
    -------
    dict of str to str
        Figure name (of :data:`FIGURES`) to its ``<svg>`` element, in the order of
        :data:`FIGURES`.
    """

    plt = plots._pyplot()
    import matplotlib

    draw = {
        "phase_plane": lambda: plots.phase_plane(result),
        **{
            f"torques_{j}": (lambda j=j: plots.joint_torques(result, j))
            for j in ("hip", "knee", "ankle", "toe")
        },
        "zmp": lambda: plots.zmp(result),
        "friction_use": lambda: plots.friction_use(result),
        "saturation": lambda: plots.saturation(result),
        "stick_figure": lambda: plots.stick_figure(result),
        "replay": None if rep is None else (lambda: plots.replay(rep)),
        "sensitivity": None if sens is None else (lambda: plots.sensitivity(sens)),
    }
    out = {}
    # text as text (searchable, smaller); a fixed hash salt, so the same figure gives the same SVG
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "topp_human"}):
        for k, (name, _) in enumerate(FIGURES):
            if draw[name] is None:
                continue
            fig = draw[name]()
            try:
                out[name] = _svg_text(fig, f"f{k}-")
            finally:
                plt.close(fig)
    return out


def _summary_rows(result) -> list:
    rows = [
        ("average speed", f"{result.average_speed:.4f} m/s = {result.speed_text()}"),
        ("step length D_s", f"{result.path.step_length:.4f} m"),
        ("step time", f"{result.step_time:.4f} s"),
        ("steps solved", f"{result.steps} ({'a stride' if result.steps == 2 else 'one step'})"),
        ("phases", ", ".join(f"{n} [{a:.4f}, {b:.4f}]" for n, a, b in result.phases)),
        ("phase durations", ", ".join(f"{n} {d:.4f} s" for n, d in
                                      result.phase_durations.items())),
        ("grid", f"{result.s.size - 1} stages; grid error "
                 + ("not estimated" if result.grid_error is None
                    else f"{100 * result.grid_error:.2g} % of the speed")),
        ("switch points s", ", ".join(f"{x:.4f}" for x in result.switch_points) or "none"),
        ("fixed-point iterations", str(result.iterations)),
        ("solve time", f"{result.solve_time:.2f} s"),
    ]  # fmt: skip
    return rows


def _jsonable_inputs(result, config) -> str:
    doc = {"settings": dict(result.settings), "subject": subject_record(result.subject)}
    if config is not None:
        inputs = config.as_dict()
        inputs["source"] = None if config.source is None else str(config.source)
        doc["config"] = inputs
    return json.dumps(jsonable(doc), indent=1, ensure_ascii=False)


def _versions() -> dict:
    out = package_versions()
    try:
        import matplotlib

        out["matplotlib"] = matplotlib.__version__
    except ImportError:  # pragma: no cover - the figures need it
        out["matplotlib"] = None
    return out


def report_html(result, *, config=None, replay: bool = True, sensitivity: bool = True,
                figures: bool = True) -> str:  # fmt: skip
    """The page of :func:`write_report` as a string (see there)."""
    sections = []
    speed = f"{result.average_speed:.4f} m/s"
    sections.append(
        '<h2 id="summary">Summary</h2>\n'
        f'<p class="speed">average speed <span id="speed">{_e(speed)}</span> '
        f"= {_e(result.speed_text())}</p>\n" + _table(("quantity", "value"), _summary_rows(result))
    )
    sections.append(
        '<h2 id="paper">Beside the paper</h2>\n'
        "<p>The paper's reported results (docs/reproduction.md explains each row).</p>\n"
        + _table(("quantity", "topp_human", "paper"), comparison_rows(result, config))
    )
    fid = result.path.fidelity()
    sections.append(
        '<h2 id="fidelity">Fidelity of the path to its pattern</h2>\n'
        "<p>Deviation of the step path from the gait pattern it follows, per joint [deg] "
        "(hip height [cm]).</p>\n" + _pre(fid.to_text())
    )
    rep = sens = None
    if replay:
        try:
            rep = _replay(result.path, subject=result.subject, n=101)
            text = rep.summary()
        except ToppHumanError as exc:
            text = f"the replay failed: {type(exc).__name__}: {exc}"
        sections.append(
            '<h2 id="replay">The recorded walk replayed on the model</h2>\n'
            "<p>The step path played at the trial's own timing (topp-human replay): what the "
            "motion needs against the constraints, the trial's force plate and Winter 1991's "
            "moments (docs/dynamic-consistency.md).</p>\n" + _pre(text)
        )
    shares = result.step_saturation()
    sat_rows = [(k, f"{100 * v:.1f} %") for k, v in shares.items()]
    phase_rows = [
        (ph, k, f"{100 * v:.1f} %")
        for ph, d in result.saturation.items()
        for k, v in sorted(d.items(), key=lambda kv: -kv[1])
    ]
    sections.append(
        '<h2 id="saturation">Saturation</h2>\n'
        "<p>The share of the step's duration each constraint binds, largest first (a "
        "constraint binds where the motion sits on its limit).</p>\n"
        + _table(("constraint", "share of the step"), sat_rows, numeric=(1,))
        + "\n<p>Per phase (share of the phase's duration):</p>\n"
        + _table(("phase", "constraint", "share"), phase_rows, numeric=(2,))
    )
    if sensitivity:
        try:
            sens = _sensitivity(result)
            text = sens.to_text()
        except ToppHumanError as exc:
            text = f"the sensitivities failed: {type(exc).__name__}: {exc}"
        sections.append(
            '<h2 id="sensitivity">Sensitivities</h2>\n'
            "<p>d(speed)/d(ln capacity) from the optimal multipliers of this solve "
            "(topp-human sensitivity).</p>\n" + _pre(text)
        )
    if figures:
        svgs = figure_svgs(result, rep=rep, sens=sens)
        captions = dict(FIGURES)
        body = "\n".join(
            f'<figure id="fig-{_e(name)}" data-figure="{_e(name)}">\n{svg}\n'
            f"<figcaption>{_e(captions[name])}</figcaption>\n</figure>"
            for name, svg in svgs.items()
        )
        sections.append(f'<h2 id="figures">Figures</h2>\n<div id="figure-list" '
                        f'data-count="{len(svgs)}">\n{body}\n</div>')  # fmt: skip
    versions = _versions()
    sections.append(
        '<h2 id="inputs">Inputs and versions</h2>\n'
        + _table(("package", "version"), [(k, v or "-") for k, v in versions.items()])
        + "\n<p>The solve's settings, the subject and the run configuration:</p>\n"
        + _pre(_jsonable_inputs(result, config))
    )
    sub = result.subject
    title = (
        f"topp_human: {sub.sex}, {sub.age_group}, {sub.mass:.1f} kg, {sub.height:.2f} m, "
        f"{3.6 * result.average_speed:.3f} km/h"
    )
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{_e(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
        f"<h1>{_e(title)}</h1>\n" + "\n".join(sections) + "\n</body>\n</html>\n"
    )


def write_report(result, path, *, config=None, replay: bool = True,
                 sensitivity: bool = True) -> Path:  # fmt: skip
    """Write one self-contained HTML page of a solved step.

    Parameters
    ----------
    result : Result
    path : str or path-like
        Output file (``.html``; its folder is created if needed).
    config : RunConfig, optional
        The configuration ``result`` was solved from: recorded with the inputs, and used to
        solve the paper's comparison cases (Anderson's published means, isometric and constant
        limits) of the "Beside the paper" table; without it those rows say so.
    replay : bool, default True
        Include the recorded walk replayed on the model (:func:`topp_human.replay`).
    sensitivity : bool, default True
        Include the sensitivities (:func:`topp_human.sensitivity`).

    Returns
    -------
    pathlib.Path
        The file written. Its figures are those of :data:`FIGURES` (each an inline ``<svg>``
        in a ``<figure data-figure="NAME">``); the speed is in the element ``#speed``
        (``f"{result.average_speed:.4f} m/s"``).

    Raises
    ------
    ConfigError
        matplotlib is not installed (``pip install "topp-human[plot]"``).
    """
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise ConfigError(
            'the report draws its figures with matplotlib: pip install "topp-human[plot]"'
        ) from None
    path = Path(path)
    text = report_html(result, config=config, replay=replay, sensitivity=sensitivity)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    logger.info("wrote %s (%d kB)", path, len(text) // 1000)
    return path
