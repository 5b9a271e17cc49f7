"""Figures are drawn from the result's own arrays and are valid images."""

import io

import numpy as np
import pytest

import topp_human as th

pytest.importorskip("matplotlib")


@pytest.fixture(scope="module")
def result():
    return th.solve(step_length=0.55, n_grid=100)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=60)
    return buf.getvalue()


def test_phase_plane_uses_the_result(result):
    from topp_human import plots

    fig = plots.phase_plane(result)
    line = fig.axes[0].lines[0]
    np.testing.assert_array_equal(line.get_xdata(), result.s)
    np.testing.assert_array_equal(line.get_ydata(), result.sdot)
    np.testing.assert_array_equal(fig.axes[0].lines[1].get_ydata(), result.sdot_max)
    assert _png(fig)[:8] == b"\x89PNG\r\n\x1a\n"


def _by_gid(ax, gid):
    found = [a for a in (*ax.lines, *ax.collections, *ax.patches) if a.get_gid() == gid]
    assert len(found) == 1, (gid, [a.get_gid() for a in ax.lines])
    return found[0]


def _gids(ax):
    return {a.get_gid() for a in (*ax.lines, *ax.collections, *ax.patches)} - {None}


@pytest.mark.parametrize("joint", ["hip", "knee", "ankle", "toe"])
def test_joint_torque_figures_draw_the_torques_limits_and_saturated_spans(result, joint):
    """The torque line is result.torques; the band edges are the limits (where the joint is
    actuated); the saturated marks are the torque exactly where a row of that joint and
    direction is in result.active, and they lie on the limit there (LP precision)."""
    from topp_human import plots

    fig = plots.joint_torques(result, joint)
    for ax, side in zip(fig.axes, "rl", strict=True):
        name = f"{joint}_{side}"
        tau = result.torques[name]
        line = _by_gid(ax, f"torque:{name}")
        np.testing.assert_array_equal(line.get_xdata(), result.s)
        np.testing.assert_array_equal(line.get_ydata(), tau)
        actuated = np.isfinite(tau)
        for col, direction in ((1, "max"), (0, "min")):
            edge = _by_gid(ax, f"limit:{name}:{direction}").get_ydata()
            lim = result.torque_limits[name][:, col]
            np.testing.assert_array_equal(edge[actuated], lim[actuated])
            assert np.all(np.isnan(edge[~actuated]))
            band = _by_gid(ax, f"band:{name}:{direction}")
            # the band is drawn above the torque: the limit is never hidden by the line
            assert band.get_zorder() > line.get_zorder()
            # its polygon spans the limit and the axis edge beyond it
            verts = np.concatenate([p.vertices for p in band.get_paths()])
            lo, hi = ax.get_ylim()
            assert np.isclose(verts[:, 1].max() if col else verts[:, 1].min(), hi if col else lo)
            keys = {f"torque:{name}:{direction}"}
            binds = np.array([bool(keys & set(a)) for a in result.active]) & actuated
            gid = f"saturated:{name}:{direction}"
            if not binds.any():
                assert gid not in _gids(ax)
                continue
            marks = _by_gid(ax, gid).get_ydata()
            hit = np.isfinite(marks)
            assert not np.any(hit & ~binds)  # marked only where the row binds ...
            np.testing.assert_array_equal(marks[hit], tau[hit])
            scale = 1.0 + np.abs(lim[hit])
            assert np.max(np.abs(tau[hit] - lim[hit]) / scale) < 1e-5  # ... on the limit
            # ... and everywhere it binds but where s̈ may jump (a stage before the point
            # binds with its own torque): phase boundaries and the points next to a switch
            jumps = [b for _, _, b in result.phases] + list(result.switch_points)
            ds = np.max(np.diff(result.s))
            for i in np.flatnonzero(binds & ~hit):
                assert np.min(np.abs(np.asarray(jumps) - result.s[i])) <= 1.5 * ds, result.s[i]
        # every phase boundary is drawn, and every phase named
        for phase, a, _b in result.phases[1:]:
            assert _by_gid(ax, f"phase:{phase}").get_xdata()[0] == a
        texts = {t.get_text() for t in ax.texts}
        assert {p[0] for p in result.phases} <= texts
    assert plots.TORQUE_SIGNS[joint] in fig.axes[0].get_ylabel()
    assert _png(fig)[:4] == b"\x89PNG"


def test_the_toe_figure_states_where_the_toe_joint_is_free(result):
    from topp_human import plots

    fig = plots.joint_torques(result, "toe")
    for ax, side in zip(fig.axes, "rl", strict=True):
        free = np.isfinite(result.torques[f"toe_{side}"])
        assert 0 < free.sum() < free.size
        first, last = np.flatnonzero(free)[[0, -1]]
        assert f"[{result.s[first]:.2f}, {result.s[last]:.2f}]" in ax.get_title()
        assert "free" in ax.get_title()


def test_torque_sign_labels_follow_the_conventions():
    """The labels state the convention of dynamics.conventions: flexion (hip, knee) and
    dorsiflexion (ankle, toe) positive; the ankle's plantarflexion capacity is the larger
    (Anderson's C1 0.095 against 0.033), so the negative side of the ankle's isometric limits
    at neutral is the larger one, as '- plantarflexion' says."""
    from topp_human import plots

    for joint in ("hip", "knee"):
        assert plots.TORQUE_SIGNS[joint] == "+ flexion / − extension"
    assert plots.TORQUE_SIGNS["ankle"] == "+ dorsiflexion / − plantarflexion"
    lo, hi = th.Subject.default().strength.limits("ankle", 0.0, 0.0)
    assert -lo > 2.0 * hi > 0.0


def test_x_axis_options_map_the_grid(result):
    from topp_human import plots

    x, label = plots.x_values(result, "time")
    np.testing.assert_array_equal(x, result.t)
    assert "[s]" in label
    x, label = plots.x_values(result, "percent")
    assert x[0] == 0.0 and x[-1] == pytest.approx(100.0)
    assert np.all(np.diff(x) > 0)
    fig = plots.joint_torques(result, "ankle", x_axis="percent")
    np.testing.assert_array_equal(_by_gid(fig.axes[0], "torque:ankle_r").get_xdata(), x)
    # the phase boundaries move with the axis: at the percent of time where s reaches them
    _, a, _ = result.phases[1]
    want = 100.0 * np.interp(a, result.s, result.t) / result.t[-1]
    assert _by_gid(fig.axes[0], "phase:SSP_FF").get_xdata()[0] == pytest.approx(want)
    assert "paper:s_c1" not in _gids(fig.axes[0])  # the paper's s only on an s axis
    with pytest.raises(th.ConfigError, match="x_axis"):
        plots.zmp(result, x_axis="seconds")


def test_the_papers_values_are_drawn_where_they_apply(result):
    from topp_human import plots
    from topp_human.paper import PAPER

    fig = plots.phase_plane(result)
    ax = fig.axes[0]
    assert _by_gid(ax, "paper:s_c1").get_xdata()[0] == PAPER["s_c1 [-]"]
    assert _by_gid(ax, "paper:s_c2").get_xdata()[0] == PAPER["s_c2 [-]"]
    assert f"{PAPER['speed, Anderson limits [km/h]']:g} km/h" in ax.get_title()
    fig = plots.phase_plane(result, paper=False)
    assert "paper:s_c1" not in _gids(fig.axes[0])


def test_zmp_figure_shades_the_support_over_each_whole_phase(result):
    """The ZMP line is result.zmp; per phase, the support region spans the phase's contact
    points at every grid point of the phase (the heel edge stays in SSP_FF, loaded or not),
    the ZMP lies inside it (the ZMP rows hold at the grid points), and the legend lists only
    drawn lines."""
    from topp_human import plots

    fig = plots.zmp(result)
    ax = fig.axes[0]
    np.testing.assert_array_equal(_by_gid(ax, "zmp").get_ydata(), result.zmp)
    # the default feet's pivots carry a sole patch: its edge is a contact point too (the
    # front heel's fore_r, the rolling rear toe link's toepad_l, the stance ball's hind_r)
    expected = {"DSP": {"heel_r", "fore_r", "toepad_l", "tip_l"}, "SSP_FF": {"heel_r", "toe_r"},
                "SSP_FR": {"hind_r", "toe_r", "tip_r"}}  # fmt: skip
    for name, a, b in result.phases:
        idx = np.flatnonzero((result.s >= a) & (result.s <= b))
        assert set(plots.support_points(result, name)) == expected[name]
        for p in expected[name]:
            edge = _by_gid(ax, f"edge:{p}@{name}")
            np.testing.assert_array_equal(edge.get_xdata(), result.s[idx])
            np.testing.assert_array_equal(edge.get_ydata(), result.landmarks[p][idx, 0])
        lo = np.min([result.landmarks[p][idx, 0] for p in expected[name]], axis=0)
        hi = np.max([result.landmarks[p][idx, 0] for p in expected[name]], axis=0)
        verts = np.concatenate([p.vertices for p in _by_gid(ax, f"support@{name}").get_paths()])
        assert verts[:, 1].min() == pytest.approx(lo.min())
        assert verts[:, 1].max() == pytest.approx(hi.max())
        # the ZMP inside (a phase's last point belongs to the next phase's forces)
        own = slice(None) if name == result.phases[-1][0] else slice(None, -1)
        z = result.zmp[idx][own]
        assert np.all((z >= lo[own] - 1e-6) & (z <= hi[own] + 1e-6))
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    drawn = {line.get_label() for line in ax.lines} | {c.get_label() for c in ax.collections}
    assert set(legend) <= drawn
    assert not any("toe_l" in t for t in legend)  # never a contact of the rolling model's step
    assert "x = 0" in ax.get_ylabel()
    assert _png(fig)[:4] == b"\x89PNG"


def test_saturation_figure_is_sorted_and_the_step_bar_weighs_the_phases(result):
    """Rows sorted by the whole-step share; the phase bars are result.saturation; the step bar
    is the phases' shares weighted by their durations (computed here from result.t), and the
    tick labels carry the glossary's phrase and the key."""
    from topp_human import glossary, plots

    fig = plots.saturation(result)
    ax = fig.axes[0]
    bars = {p.get_gid(): p.get_width() for p in ax.patches}
    labels = [t.get_text() for t in ax.get_yticklabels()]  # top to bottom
    keys = [lab.rsplit("(", 1)[1].rstrip(")") for lab in labels]
    assert set(keys) == {g.split("|")[1] for g in bars}
    assert labels == [glossary.label(k) for k in keys]
    step = [bars[f"step|{k}"] for k in keys]
    assert step == sorted(step, reverse=True)
    ys = [bars[f"step|{k}"] for k in keys]  # the bar of the first key is the top one
    tops = [next(p for p in ax.patches if p.get_gid() == f"step|{k}").get_y() for k in keys]
    assert tops == sorted(tops) and ys[0] == max(ys)  # y axis inverted: first row on top
    assert ax.yaxis_inverted()
    for phase, shares in result.saturation.items():
        for k, v in shares.items():
            assert bars[f"{phase}|{k}"] == pytest.approx(100 * v)
    for k in keys:
        weighted = 0.0
        for phase, a, b in result.phases:
            ta, tb = np.interp([a, b], result.s, result.t)
            weighted += result.saturation[phase].get(k, 0.0) * (tb - ta) / result.t[-1]
        assert bars[f"step|{k}"] == pytest.approx(100 * weighted, abs=0.6)
    assert _png(fig)[:4] == b"\x89PNG"


def test_pattern_figure_draws_the_path_and_its_pattern(result):
    """Path lines are the result's joint angles in degrees; pattern lines are the pattern's
    channels at the gait phase the path shows (the knee and ankle read directly from the
    GaitPattern, the left leg half a cycle later)."""
    from topp_human import plots

    fig = plots.pattern(result)
    phi = result.path.gait_phase(result.s)
    pat = result.path.pattern
    for ax, joint in zip(fig.axes[:3], ("hip", "knee", "ankle"), strict=True):
        for side in "rl":
            name = f"{joint}_{side}"
            path_line = _by_gid(ax, f"path:{name}").get_ydata()
            np.testing.assert_allclose(path_line, np.degrees(result.joint_angles[name]))
            if joint != "hip":
                want = np.degrees(pat.evaluate(joint, phi, leg=side))
                np.testing.assert_allclose(_by_gid(ax, f"pattern:{name}").get_ydata(), want,
                                           atol=1e-9)  # fmt: skip
    trunk = _by_gid(fig.axes[3], "pattern:trunk").get_ydata()
    np.testing.assert_allclose(trunk, np.degrees(pat.evaluate("trunk", phi)), atol=1e-9)
    assert _png(fig)[:4] == b"\x89PNG"


def test_ground_reaction_figure_sums_the_contacts_and_shows_the_force_plate(result):
    """Per foot, the sum of its contact forces over m g; the whole body is their sum, and its
    vertical component averages 1 body weight over the step time (momentum balance over a
    periodic step: the mean vertical ground force carries the weight, to the grid's
    trapezoid error). The force plate is the trial's right foot at the path's gait phase."""
    from topp_human import plots
    from topp_human.pattern.reference import force_plate

    fig = plots.ground_reactions(result)
    mass = sum(link["mass"] for link in result.links.values())
    weight = 9.81 * mass
    f = result.contact_forces
    for ax, k, axis in ((fig.axes[0], 0, "x"), (fig.axes[1], 1, "z")):
        points = ("heel", "fore", "hind", "toe", "toepad", "tip")  # with the patches' edges
        right = sum(f[f"{p}_r"][:, k] for p in points) / weight
        left = sum(f[f"{p}_l"][:, k] for p in points) / weight
        np.testing.assert_allclose(_by_gid(ax, f"model:right:{axis}").get_ydata(), right)
        np.testing.assert_allclose(_by_gid(ax, f"model:left:{axis}").get_ydata(), left)
        body = _by_gid(ax, f"model:body:{axis}").get_ydata()
        np.testing.assert_allclose(body, right + left)
        plate = force_plate().right_foot(result.path.gait_phase(result.s))[:, k] / 9.81
        np.testing.assert_allclose(_by_gid(ax, f"plate:right:{axis}").get_ydata(), plate)
    fz = _by_gid(fig.axes[1], "model:body:z").get_ydata()
    mean = np.trapezoid(fz, result.t) / result.t[-1]
    assert mean == pytest.approx(1.0, abs=0.02)
    fig = plots.ground_reactions(result, reference=False)
    assert not any(str(g).startswith("plate:") for g in _gids(fig.axes[0]))


def test_bad_joint_is_rejected(result):
    from topp_human import plots

    with pytest.raises(th.ConfigError, match="joint"):
        plots.joint_torques(result, "elbow")


def _is_png(path) -> bool:
    from PIL import Image

    with open(path, "rb") as fh:
        if fh.read(8) != b"\x89PNG\r\n\x1a\n":
            return False
    with Image.open(path) as im:
        im.verify()
    return True


def test_friction_use_uses_the_result(result):
    from types import SimpleNamespace

    from topp_human import plots

    fig = plots.friction_use(result)
    f = result.contact_forces
    for ax, side in zip(fig.axes, ("r", "l"), strict=True):
        # every contact point of the foot, the sole patches' edges too
        pts = [f"{p}_{side}" for p in ("heel", "fore", "hind", "toe", "toepad", "tip")]
        fx = sum(f[p][:, 0] for p in pts)
        fz = sum(f[p][:, 1] for p in pts)
        with np.errstate(divide="ignore", invalid="ignore"):
            expect = np.abs(fx) / fz
        got = ax.lines[0].get_ydata()
        on = ~np.isnan(got)
        assert on.sum() > 10
        np.testing.assert_allclose(got[on], expect[on], rtol=1e-12)
        assert np.all(fz[~on] <= 1e-3 * np.max(np.abs(fz)) + 1e-12)
        np.testing.assert_array_equal(ax.lines[1].get_ydata(), np.full(result.s.size, 0.67))
        assert np.nanmax(got) <= 0.67 * (1 + 1e-6)  # the friction rows hold at the grid points
    assert _png(fig)[:4] == b"\x89PNG"
    # a solve without friction limit: no mu line
    fake = SimpleNamespace(**{k: getattr(result, k) for k in ("s", "phases", "contact_forces")})
    fake.settings = {"friction": None}
    fig = plots.friction_use(fake)
    assert all(line.get_label() != "μ = 0.67" for line in fig.axes[0].lines)


def test_stick_figure_uses_the_landmarks(result):
    from topp_human import plots

    fig = plots.stick_figure(result, n=5, spacing=0.4)
    ax = fig.axes[0]
    body = [line for line in ax.lines if line.get_gid() != "ground"]
    assert len(body) == 5 * len(plots.CHAINS)
    frames = []
    for line in body:
        chain, i = line.get_gid().split("@")
        i = int(i)
        if i not in frames:
            frames.append(i)
        k = frames.index(i)
        pts = np.array([result.landmarks[p][i] for p in plots.CHAINS[chain]])
        np.testing.assert_allclose(line.get_xdata(), pts[:, 0] + 0.4 * k, atol=1e-12)
        np.testing.assert_array_equal(line.get_ydata(), pts[:, 1])
    assert frames[0] == 0 and frames[-1] == result.s.size - 1  # t = 0 and t = step time
    assert np.all(np.diff(result.t[frames]) > 0)
    assert _png(fig)[:4] == b"\x89PNG"
    with pytest.raises(th.ConfigError, match="n ="):
        plots.stick_figure(result, n=1)


def test_report_draws_everything_without_solving(result, tmp_path, monkeypatch):
    from PIL import Image

    import topp_human.api as api
    from topp_human import plots

    def no_solve(*args, **kwargs):
        raise AssertionError("a figure re-solved")

    monkeypatch.setattr(th, "solve", no_solve)
    monkeypatch.setattr(api, "solve", no_solve)
    paths = plots.report(result, tmp_path / "figs", dpi=40, fps=10)
    names = [p.name for p in paths]
    assert names == [f"{n}.png" for n in plots.REPORT_FIGURES] + ["stride.gif"]
    assert len(plots.REPORT_FIGURES) == 11
    for p in paths[:-1]:
        assert _is_png(p), p
    gif = paths[-1]
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    # a stride (twice the step time) at 10 frames per second, its end not repeated
    expected = int(np.ceil(2.0 * result.step_time * 10))
    assert len(plots.animation_frames(result, 10)) == expected
    with Image.open(gif) as im:
        assert im.n_frames == expected
        assert im.info["duration"] == 100  # real time: 1 / fps per frame [ms]
    with pytest.raises(th.ConfigError, match="fps"):
        plots.animation(result, tmp_path / "x.gif", fps=0)


def test_stick_figure_is_in_physical_x_with_its_phases(result):
    from topp_human import plots

    fig = plots.stick_figure(result, n=6)
    ax = fig.axes[0]
    starts = [a for _, a, _ in result.phases]
    for line in ax.lines:
        gid = line.get_gid()
        if gid == "ground":
            continue
        chain, i = gid.split("@")
        pts = np.array([result.landmarks[p][int(i)] for p in plots.CHAINS[chain]])
        np.testing.assert_array_equal(line.get_xdata(), pts[:, 0])  # no shift
    labels = [t.get_text() for t in ax.texts if " s " in t.get_text()]
    assert len(labels) == 6
    for text in labels:
        t, phase = float(text.split(" s ")[0]), text.split(" s ")[1]
        i = int(np.argmin(np.abs(result.t - t)))
        k = int(np.searchsorted(starts, result.s[i], side="right")) - 1
        assert phase == result.phases[k][0]
    assert "x = 0" in ax.get_xlabel() and "further" not in ax.get_xlabel()
    for name, a, b in result.phases:
        verts = _by_gid(ax, f"phase-bar:{name}").get_paths()[0].vertices
        xa, xb = np.interp([a, b], result.s, result.landmarks["hip"][:, 0])
        assert verts[:, 0].min() == pytest.approx(xa) and verts[:, 0].max() == pytest.approx(xb)
    fig = plots.stick_figure(result, n=3, spacing=0.4)
    assert "0.4 m" in fig.axes[0].get_xlabel()


def test_the_stride_animation_is_the_step_and_its_mirror_without_a_jump(result):
    """Step 2 is step 1 with the legs exchanged, moved forward by the step length; the stride
    ends where it starts, 2 D_s further on (the loop closes: with the view following at the
    average speed the last pose is the first)."""
    from topp_human import plots

    t, lm = plots.stride_motion(result)
    n = result.s.size
    d = result.path.step_length
    np.testing.assert_allclose(t[n - 1 :], result.t[-1] + result.t)
    np.testing.assert_allclose(lm["ankle_l"][n - 1 :], result.landmarks["ankle_r"] + [d, 0.0])
    np.testing.assert_allclose(lm["knee_r"][n - 1 :], result.landmarks["knee_l"] + [d, 0.0])
    np.testing.assert_allclose(lm["hip"][n - 1 :], result.landmarks["hip"] + [d, 0.0])
    for p, v in lm.items():
        np.testing.assert_allclose(v[-1], v[0] + [2.0 * d, 0.0], atol=1e-9, err_msg=p)
    # no jump where the steps join: the step ends in the mirror of its start, D_s on (the
    # path's periodicity, which the joined motion relies on)
    for p, v in result.landmarks.items():
        q = p[:-1] + {"r": "l", "l": "r"}[p[-1]] if p.endswith(("_r", "_l")) else p
        np.testing.assert_allclose(v[-1], result.landmarks[q][0] + [d, 0.0], atol=1e-9)


def test_report_writes_every_format_at_the_dpi(result, tmp_path):
    from PIL import Image

    from topp_human import plots

    paths = plots.report(result, tmp_path, formats="svg,pdf,png", dpi=50, gif=False,
                         x_axis="time")  # fmt: skip
    assert len(paths) == 3 * len(plots.REPORT_FIGURES)
    for p in paths:
        head = p.read_bytes()[:200]
        if p.suffix == ".svg":
            assert b"<svg" in head or b"<?xml" in head
        elif p.suffix == ".pdf":
            assert head.startswith(b"%PDF")
        else:
            with Image.open(p) as im:
                assert im.info["dpi"][0] == pytest.approx(50, abs=0.5)
    with pytest.raises(th.ConfigError, match="jpeg"):
        plots.report(result, tmp_path, formats=("jpeg",))
