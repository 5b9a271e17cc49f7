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


@pytest.mark.parametrize("joint", ["hip", "knee", "ankle", "toe"])
def test_joint_torque_figures(result, joint):
    from topp_human import plots

    fig = plots.joint_torques(result, joint)
    tau = fig.axes[0].lines[0].get_ydata()
    np.testing.assert_array_equal(tau, result.torques[f"{joint}_r"])
    np.testing.assert_array_equal(
        fig.axes[1].lines[2].get_ydata(), result.torque_limits[f"{joint}_l"][:, 1]
    )
    assert _png(fig)[:4] == b"\x89PNG"


def test_zmp_and_saturation_figures(result):
    from topp_human import plots

    fig = plots.zmp(result)
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_ydata(), result.zmp)
    assert _png(fig)[:4] == b"\x89PNG"
    fig = plots.saturation(result)
    widths = [p.get_width() for p in fig.axes[0].patches]
    assert max(widths) == pytest.approx(
        100 * max(max(v.values()) for v in result.saturation.values())
    )
    assert _png(fig)[:4] == b"\x89PNG"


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
        pts = (f"heel_{side}", f"toe_{side}", f"tip_{side}")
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

    import topp_human.solver.engine as engine
    from topp_human import plots

    def no_solve(*args, **kwargs):
        raise AssertionError("a figure re-solved")

    monkeypatch.setattr(th, "solve", no_solve)
    monkeypatch.setattr(engine, "solve", no_solve)
    paths = plots.report(result, tmp_path / "figs", dpi=40, fps=10)
    names = [p.name for p in paths]
    assert names == [
        "phase_plane.png",
        "torques_hip.png",
        "torques_knee.png",
        "torques_ankle.png",
        "torques_toe.png",
        "zmp.png",
        "friction_use.png",
        "saturation.png",
        "stick_figure.png",
        "step.gif",
    ]
    for p in paths[:-1]:
        assert _is_png(p), p
    gif = paths[-1]
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    expected = len(plots.animation_frames(result, 10))
    assert expected == int(np.floor(result.step_time * 10)) + 1
    with Image.open(gif) as im:
        assert im.n_frames == expected
        assert im.info["duration"] == 100  # real time: 1 / fps per frame [ms]
    with pytest.raises(th.ConfigError, match="fps"):
        plots.animation(result, tmp_path / "x.gif", fps=0)
