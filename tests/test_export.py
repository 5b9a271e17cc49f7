"""Exports read back equal the result's own arrays (CSV, JSON) and OpenSim's .mot layout."""

import csv
import json
import math
import re

import numpy as np
import pytest

import topp_human
from topp_human import export
from topp_human.dynamics.conventions import JOINTS

TOL = 1e-12


@pytest.fixture(scope="module")
def result():
    return topp_human.solve(topp_human.Subject.default(), step_length=0.55, n_grid=120)


@pytest.fixture(scope="module")
def csv_dir(result, tmp_path_factory):
    out = tmp_path_factory.mktemp("csv")
    files = export.to_csv(result, out)
    assert all(f.parent == out and f.suffix == ".csv" for f in files)
    return out


def _read(path):
    """A CSV table's column names and rows, its leading ``#`` comment lines skipped."""
    with open(path, newline="") as fh:
        lines = fh.readlines()
    start = next(k for k, ln in enumerate(lines) if not ln.startswith("#"))
    assert all(not ln.startswith("#") for ln in lines[start:])  # comments only at the top
    rows = list(csv.reader(lines[start:]))
    return rows[0], rows[1:]


def _comments(path):
    with open(path, encoding="utf-8") as fh:
        return [ln.rstrip("\n") for ln in fh if ln.startswith("#")]


# the sign conventions each table must state (a phrase of each)
SIGNS = {
    "torques": ("flexion positive", "dorsiflexion positive", "distal segment"),
    "torque_limits": ("flexion positive",),
    "joint_angles": ("flexion positive", "dorsiflexion positive"),
    "joint_velocities": ("flexion positive",),
    "contact_forces": ("ground's force on the body", "Fz > 0 pushes up", "x forward", "z up"),
    "zmp": ("x forward", "right (stance) heel at s = 0"),
    "landmarks": ("x forward", "z up"),
    "links": ("counter-clockwise from +x", "x forward"),
    "profile": ("path position",),
}


def test_every_csv_states_units_and_signs(csv_dir):
    for path in csv_dir.glob("*.csv"):
        text = "\n".join(_comments(path))
        assert f"table {path.stem}" in text, path.name
        assert "# units: SI" in text, path.name
        for phrase in SIGNS.get(path.stem, ()):
            assert phrase in text, (path.name, phrase)
    # pandas reads the tables with comment="#" (the README's way)
    pd = pytest.importorskip("pandas")
    frame = pd.read_csv(csv_dir / "torques.csv", comment="#")
    assert list(frame.columns)[:2] == ["s [-]", "t [s]"]


def _column(path, name):
    header, body = _read(path)
    k = header.index(name)
    return np.array([float(r[k]) for r in body])


def _close(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape
    assert np.array_equal(np.isnan(a), np.isnan(b))
    ok = ~np.isnan(a)
    assert np.all(np.abs(a[ok] - b[ok]) <= TOL * (1.0 + np.abs(b[ok])))


def test_every_header_has_a_unit(csv_dir):
    for path in csv_dir.glob("*.csv"):
        header, body = _read(path)
        for name in header:
            if name == "value":  # summary.csv: the unit is the row's own "unit" column
                continue
            assert re.fullmatch(r"[A-Za-z0-9_]+ \[[^\]]+\]", name), (path.name, name)
        assert all(len(r) == len(header) for r in body), path.name


def test_csv_profile_round_trip(result, csv_dir):
    f = csv_dir / "profile.csv"
    for name, arr in [
        ("s [-]", result.s),
        ("t [s]", result.t),
        ("sdot [1/s]", result.sdot),
        ("sddot [1/s^2]", result.sddot),
        ("sdot_max [1/s]", result.sdot_max),
    ]:
        _close(_column(f, name), arr)
    header, body = _read(f)
    active = [r[header.index("active [-]")] for r in body]
    assert active == [";".join(a) for a in result.active]
    phases = [r[header.index("phase [-]")] for r in body]
    assert phases[0] == "DSP" and phases[-1] == "SSP_FR"
    for (name, a, b), want in zip(result.phases, ("DSP", "SSP_FF", "SSP_FR"), strict=True):
        assert name == want
        inside = [p for p, s in zip(phases, result.s, strict=True) if a < s < b]
        assert set(inside) == {name}


def test_csv_quantities_round_trip(result, csv_dir):
    for j in JOINTS:
        _close(_column(csv_dir / "torques.csv", f"torque_{j} [N*m]"), result.torques[j])
        lim = result.torque_limits[j]
        _close(_column(csv_dir / "torque_limits.csv", f"torque_min_{j} [N*m]"), lim[:, 0])
        _close(_column(csv_dir / "torque_limits.csv", f"torque_max_{j} [N*m]"), lim[:, 1])
        _close(_column(csv_dir / "joint_angles.csv", f"angle_{j} [rad]"), result.joint_angles[j])
        _close(
            _column(csv_dir / "joint_velocities.csv", f"velocity_{j} [rad/s]"),
            result.joint_velocities[j],
        )
    assert np.isnan(result.torques["toe_r"]).any()  # NaN survives the round trip (checked above)
    for p, f in result.contact_forces.items():
        _close(_column(csv_dir / "contact_forces.csv", f"force_x_{p} [N]"), f[:, 0])
        _close(_column(csv_dir / "contact_forces.csv", f"force_z_{p} [N]"), f[:, 1])
    for p, xy in result.landmarks.items():
        _close(_column(csv_dir / "landmarks.csv", f"{p}_z [m]"), xy[:, 1])
    for link, props in result.links.items():
        _close(_column(csv_dir / "links.csv", f"com_x_{link} [m]"), props["com"][:, 0])
        _close(_column(csv_dir / "links.csv", f"angle_{link} [rad]"), props["angle"])
    _close(_column(csv_dir / "zmp.csv", "zmp_x [m]"), result.zmp)
    _close(_column(csv_dir / "switch_points.csv", "s [-]"), result.switch_points)


def test_csv_saturation_and_summary(result, csv_dir):
    header, body = _read(csv_dir / "saturation.csv")
    got = {(r[0], r[1]): float(r[2]) for r in body}
    want = {(ph, c): v for ph, shares in result.saturation.items() for c, v in shares.items()}
    assert got.keys() == want.keys()
    assert all(abs(got[k] - want[k]) <= TOL for k in want)
    header, body = _read(csv_dir / "summary.csv")
    summary = {r[0]: (float(r[1]), r[2]) for r in body}
    assert summary["average_speed"] == (result.average_speed, "m/s")
    assert summary["step_time"] == (result.step_time, "s")
    assert abs(summary["step_length"][0] - 0.55) < 1e-9
    # the package's own reader agrees
    back = export.read_csv(csv_dir / "link_properties.csv")
    assert back["link [-]"] == list(result.links)
    _close(back["mass [kg]"], [p["mass"] for p in result.links.values()])


def _strict_json(path):
    def bad(name):
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(path.read_text(), parse_constant=bad)


def _nan(x):
    if isinstance(x, list):
        return [_nan(v) for v in x]
    return math.nan if x is None else x


def test_json_round_trip(result, tmp_path):
    path = export.to_json(result, tmp_path / "r.json", inputs={"run": {"step_length": 0.55}})
    doc = _strict_json(path)  # NaN written as null: strict JSON
    arr = doc["arrays"]
    for name in ("s", "t", "sdot", "sddot", "sdot_max", "zmp"):
        _close(_nan(arr[name]), getattr(result, name))
    for j in JOINTS:
        _close(_nan(arr["torques"][j]), result.torques[j])
        _close(_nan(arr["torque_limits"][j]), result.torque_limits[j])
        _close(arr["joint_angles"][j], result.joint_angles[j])
        _close(arr["joint_velocities"][j], result.joint_velocities[j])
    for p in result.contact_forces:
        _close(arr["contact_forces"][p], result.contact_forces[p])
    for link, props in result.links.items():
        _close(arr["links"][link]["com"], props["com"])
        assert arr["links"][link]["mass"] == props["mass"]
    assert [tuple(a) for a in arr["active"]] == list(result.active)
    assert None in arr["torques"]["toe_r"]
    assert doc["scalars"]["step_time"] == result.step_time
    conv = doc["conventions"]
    assert "flexion positive" in conv["joints"] and "dorsiflexion positive" in conv["joints"]
    assert "x forward" in conv["frame"] and "z up" in conv["frame"]
    assert "ground's force on the body" in conv["forces"]
    assert doc["units"]["torques"] == "N*m"
    assert doc["inputs"]["settings"] == _nan_free(dict(result.settings))
    assert doc["inputs"]["subject"]["mass"] == 70.0
    assert doc["inputs"]["subject"]["strength_scale"]["ankle_plantarflexion"] == 1.0
    assert doc["inputs"]["config"] == {"run": {"step_length": 0.55}}
    versions = doc["versions"]
    for pkg in ("topp_human", "numpy", "scipy", "toppra", "qpsolvers", "clarabel"):
        assert pkg in versions
    assert versions["topp_human"] == topp_human.__version__
    assert versions["numpy"] == np.__version__


def _nan_free(d):
    return json.loads(json.dumps(d))


def _read_mot(path):
    lines = path.read_text().splitlines()
    end = lines.index("endheader")
    header = lines[:end]
    columns = lines[end + 1].split("\t")
    data = np.array([[float(v) for v in ln.split("\t")] for ln in lines[end + 2 :]])
    meta = dict(ln.split("=", 1) for ln in header if "=" in ln)
    return header, meta, columns, data


def test_mot_layout_and_values(result, tmp_path):
    path = export.to_mot(result, tmp_path / "step.mot", stride=False)
    header, meta, columns, data = _read_mot(path)
    assert header[0] == "step"
    text = "\n".join(header)
    assert "one step (right leg in stance)" in text
    assert "hip joint centre" in text and "flexion positive" in text
    assert meta["version"] == "1"
    assert meta["inDegrees"] == "yes"
    assert int(meta["nRows"]) == data.shape[0] == result.t.size
    assert int(meta["nColumns"]) == data.shape[1] == len(columns)
    assert columns[0] == "time"
    col = {name: data[:, k] for k, name in enumerate(columns)}
    _close(col["time"], result.t)
    assert np.all(np.diff(col["time"]) > 0)
    for joint, name in export.MOT_COLUMNS.items():
        _close(col[name], np.degrees(result.joint_angles[joint]))
    _close(col["pelvis_tx"], result.landmarks["hip"][:, 0])
    _close(col["pelvis_ty"], result.landmarks["hip"][:, 1])
    _close(col["pelvis_tilt"], np.degrees(result.links["trunk"]["angle"] - np.pi / 2))
    # topp_human's own column names carry the same numbers
    _, _, own, data2 = _read_mot(
        export.to_mot(result, tmp_path / "own.mot", names="topp_human", stride=False)
    )
    assert own[4:] == list(JOINTS)
    np.testing.assert_array_equal(data2, data)
    with pytest.raises(topp_human.ConfigError, match="names"):
        export.to_mot(result, tmp_path / "x.mot", names="gait2392")


def test_mot_stride_is_the_step_then_its_mirror(result, tmp_path):
    """The default .mot is a stride: the step's rows, then its mirror (right and left joint
    angles swapped, time after the step, pelvis one step length ahead), without repeating the
    step's last row; the mirror's first row continues the step (the path is periodic)."""
    step = _read_mot(export.to_mot(result, tmp_path / "step.mot", stride=False))
    header, meta, columns, data = _read_mot(export.to_mot(result, tmp_path / "stride.mot"))
    assert "a stride: the step (right leg in stance) followed by its mirror" in "\n".join(header)
    n = result.t.size
    assert int(meta["nRows"]) == data.shape[0] == 2 * n - 1
    np.testing.assert_array_equal(data[:n], step[3])
    col = {name: data[:, k] for k, name in enumerate(columns)}
    assert np.all(np.diff(col["time"]) > 0)
    _close(col["time"][n:], result.t[1:] + result.t[-1])
    _close(col["pelvis_tx"][n:], result.landmarks["hip"][1:, 0] + 0.55)
    _close(col["pelvis_ty"][n:], result.landmarks["hip"][1:, 1])
    for right, left in (("hip_r", "hip_l"), ("knee_r", "knee_l"), ("ankle_r", "ankle_l")):
        _close(col[export.MOT_COLUMNS[right]][n:], np.degrees(result.joint_angles[left][1:]))
        _close(col[export.MOT_COLUMNS[left]][n:], np.degrees(result.joint_angles[right][1:]))
    # continuity at the junction: the step's end is the mirror of its start (within the
    # largest change between two grid points of the step)
    for name in ("hip_flexion_r", "knee_angle_l", "ankle_angle_r", "pelvis_tilt", "pelvis_ty"):
        jump = abs(col[name][n] - col[name][n - 1])
        assert jump <= 2.0 * np.max(np.abs(np.diff(col[name][:n]))) + 1e-9, name


def test_mot_pelvis_offset(result, tmp_path):
    """pelvis_offset moves the pelvis position by the offset turned by the tilt: at zero tilt
    by the offset itself; its length is kept at every row."""
    base = _read_mot(export.to_mot(result, tmp_path / "a.mot"))
    off = (0.0707, 0.0661)
    head, _, columns, data = _read_mot(export.to_mot(result, tmp_path / "b.mot", pelvis_offset=off))
    assert "pelvis origin at (0.0707, 0.0661) m" in "\n".join(head)
    k = columns.index("pelvis_tx")
    dx, dz = data[:, k] - base[3][:, k], data[:, k + 1] - base[3][:, k + 1]
    np.testing.assert_allclose(np.hypot(dx, dz), np.hypot(*off), rtol=1e-12)
    tilt = np.radians(data[:, columns.index("pelvis_tilt")])
    np.testing.assert_allclose(np.arctan2(dz, dx) - tilt, np.arctan2(off[1], off[0]), atol=1e-9)
    with pytest.raises(topp_human.ConfigError, match="pelvis_offset"):
        export.to_mot(result, tmp_path / "c.mot", pelvis_offset=(1.0,))
