"""Tests of ductuav.airfoil: CSV format, Viterna extension, interpolation, d1a_blended polar.

Reference features of d1a_blended: Halwick (2012) sec. 2.2.3 (CL_max ~0.80 at ~11 deg,
CL(0) ~0.11, drag bucket -2..+5 deg, Cd_min ~0.054), see shared/reference/psu_d1a_facts.md.
"""

from __future__ import annotations

import numpy as np
import pytest

from ductuav.airfoil import Polar, load_polar
from ductuav.airfoil.polar import bundled_polar_names
from ductuav.airfoil.viterna import viterna_cd_max
from ductuav.errors import ConfigError

AR = 6.0
D = np.pi / 180.0


@pytest.fixture(scope="module")
def d1a() -> Polar:
    return load_polar("d1a_blended", AR)


def _cl(p, a_deg):
    return np.asarray(p.coefficients(np.asarray(a_deg, float) * D)[0])


def _cd(p, a_deg):
    return np.asarray(p.coefficients(np.asarray(a_deg, float) * D)[1])


# ---------------------------------------------------------------- Viterna extension


def test_cd_max_formula(d1a):
    assert viterna_cd_max(AR) == pytest.approx(1.11 + 0.018 * AR, abs=1e-15)
    assert d1a.cd_max == pytest.approx(1.218, abs=1e-12)
    with pytest.raises(ConfigError, match="aspect_ratio"):
        viterna_cd_max(60.0)


def test_continuity_at_table_ends(d1a):
    for end in (d1a.alpha_deg[0], d1a.alpha_deg[-1]):
        cl_in, cd_in = d1a.coefficients(np.array([end - 0.01, end + 0.01]) * D)
        assert abs(cl_in[0] - cl_in[1]) < 5e-3
        assert abs(cd_in[0] - cd_in[1]) < 5e-3
    # value at the end node is the table value
    assert _cl(d1a, d1a.alpha_deg[-1]) == pytest.approx(d1a.cl_table[-1], abs=1e-6)
    assert _cd(d1a, d1a.alpha_deg[0]) == pytest.approx(d1a.cd_table[0], abs=1e-6)


@pytest.mark.parametrize("a90", [90.0, -90.0])
def test_values_at_90(d1a, a90):
    assert abs(float(_cd(d1a, a90)) - d1a.cd_max) < 1e-9
    assert abs(float(_cl(d1a, a90))) < 1e-9


@pytest.mark.parametrize("a180", [180.0, -180.0])
def test_lift_zero_at_180(d1a, a180):
    assert abs(float(_cl(d1a, a180))) < 1e-9


def test_sign_pattern(d1a):
    a_s, a_n = d1a.alpha_deg[-1], d1a.alpha_deg[0]
    assert np.all(_cl(d1a, np.linspace(a_s, 90, 200)[1:-1]) > 0)
    assert np.all(_cl(d1a, np.linspace(90, 180, 200)[1:-1]) < 0)
    assert np.all(_cl(d1a, np.linspace(-90, a_n, 200)[1:-1]) < 0)
    assert np.all(_cl(d1a, np.linspace(-180, -90, 200)[1:-1]) > 0)
    assert np.all(_cd(d1a, np.linspace(-180, 180, 3601)) > 0)


def test_periodicity(d1a):
    a = np.linspace(-7.0, 7.0, 1001)
    cl0, cd0 = d1a.coefficients(a)
    for k in (-2, 1, 3):
        cl1, cd1 = d1a.coefficients(a + 2 * np.pi * k)
        np.testing.assert_allclose(cl1, cl0, atol=1e-9)
        np.testing.assert_allclose(cd1, cd0, atol=1e-9)


@pytest.mark.parametrize("where", ["neg_end", "pos_end", "seam", "node_mid"])
def test_c1_one_sided_slopes(d1a, where):
    a0_deg = {
        "neg_end": d1a.alpha_deg[0],
        "pos_end": d1a.alpha_deg[-1],
        "seam": 180.0,
        "node_mid": 37.3,
    }[where]
    a0 = a0_deg * D
    h = 1e-7
    for k in (0, 1):  # cl, cd
        f0 = d1a.coefficients(a0)[k]
        right = (d1a.coefficients(a0 + h)[k] - f0) / h
        left = (f0 - d1a.coefficients(a0 - h)[k]) / h
        scale = max(1.0, abs(right))
        assert abs(right - left) < 1e-3 * scale, (where, k, left, right)


def test_continuity_dense_everywhere(d1a):
    a = np.linspace(-np.pi, np.pi, 200001)
    cl, cd = d1a.coefficients(a)
    step = a[1] - a[0]
    dcl, dcd = d1a.cl_cd_slopes(a)
    bound = 1.01 * step * np.maximum(np.abs(dcl[:-1]), np.abs(dcl[1:])) + 1e-9
    assert np.all(np.abs(np.diff(cl)) <= bound + 1e-4)
    assert np.all(np.abs(np.diff(cd)) <= 1e-4 + 1.01 * step * np.abs(dcd).max())


# ---------------------------------------------------------------- interpolation


def test_reproduces_table_nodes(d1a):
    cl, cd = d1a.coefficients(d1a.alpha_deg * D)
    np.testing.assert_allclose(cl, d1a.cl_table, atol=1e-6)
    np.testing.assert_allclose(cd, d1a.cd_table, atol=1e-6)


def test_slopes_match_central_differences(d1a):
    rng = np.random.default_rng(1)
    a = rng.uniform(-np.pi, np.pi, 500)
    h = 1e-6
    dcl, dcd = d1a.cl_cd_slopes(a)
    clp, cdp = d1a.coefficients(a + h)
    clm, cdm = d1a.coefficients(a - h)
    np.testing.assert_allclose(dcl, (clp - clm) / (2 * h), atol=1e-4 * (1 + np.abs(dcl).max()))
    np.testing.assert_allclose(dcd, (cdp - cdm) / (2 * h), atol=1e-4 * (1 + np.abs(dcd).max()))


def test_shapes_and_scalar(d1a):
    a = np.zeros((2, 16, 128))
    cl, cd = d1a.coefficients(a)
    assert cl.shape == a.shape and cd.shape == a.shape
    dcl, dcd = d1a.cl_cd_slopes(a)
    assert dcl.shape == a.shape and dcd.shape == a.shape
    cl0, cd0 = d1a.coefficients(0.0)
    assert np.shape(cl0) == () and float(cl0) == pytest.approx(cl[0, 0, 0])
    e_cl, e_cd = d1a.coefficients(np.empty((0, 3)))
    assert e_cl.shape == (0, 3) and e_cd.shape == (0, 3)
    # input not modified
    b = np.full(4, 0.1)
    d1a.coefficients(b)
    assert np.all(b == 0.1)


def test_from_table_analytic_no_overshoot():
    alpha = np.arange(-15.0, 15.5, 0.5)
    cl = 2 * np.pi * np.sin(alpha * D) * np.cos(alpha * D) * 0.5 + 0.1
    cd = 0.02 + 0.5 * np.sin(alpha * D) ** 2
    p = Polar.from_table(alpha, cl, cd, aspect_ratio=10.0, reynolds=1e5, name="ana")
    assert p.cd_max == pytest.approx(1.11 + 0.18)
    x = np.linspace(-15, 15, 3001)
    np.testing.assert_allclose(_cl(p, x), np.interp(x, alpha, cl), atol=2e-3)
    assert _cd(p, x).min() >= cd.min() - 1e-12
    assert p.name == "ana" and p.reynolds == 1e5


def test_from_table_validation():
    a = np.arange(-10.0, 11.0, 1.0)
    cl, cd = 0.1 * a, np.full(a.size, 0.05)
    with pytest.raises(ConfigError, match="aspect_ratio"):
        Polar.from_table(a, cl, cd, aspect_ratio=0.0)
    with pytest.raises(ConfigError, match="cd"):
        Polar.from_table(a, cl, -cd, aspect_ratio=6.0)
    with pytest.raises(ConfigError, match="strictly increasing"):
        Polar.from_table(a[::-1], cl, cd, aspect_ratio=6.0)
    with pytest.raises(ConfigError, match=r"\(0, 90\)"):
        Polar.from_table(a + 20.0, cl, cd, aspect_ratio=6.0)


# ---------------------------------------------------------------- d1a_blended features


def test_d1a_features(d1a):
    x = np.arange(-20.0, 20.0 + 1e-9, 0.01)
    cl, cd = _cl(d1a, x), _cd(d1a, x)
    k = int(np.argmax(cl))
    assert 0.78 <= cl[k] <= 0.82
    assert 10.5 <= x[k] <= 11.5
    assert 0.10 <= float(_cl(d1a, 0.0)) <= 0.12
    bucket = (x >= -2.0) & (x <= 5.0)
    assert 0.052 <= cd[bucket].min() <= 0.056
    assert cd.min() == pytest.approx(cd[bucket].min(), abs=1e-6)  # minimum lies in the bucket
    j = int(np.argmin(cl))
    assert -10.0 <= x[j] <= -8.0 and -0.55 <= cl[j] <= -0.45
    assert d1a.reynolds == 70000.0
    assert "Halwick 2012" in d1a.source
    assert "make_d1a_polar" in d1a.metadata["generator"]
    assert d1a.name == "d1a_blended"


def test_all_bundled_polars_load():
    names = bundled_polar_names()
    assert "d1a_blended" in names
    for n in names:
        p = load_polar(n, AR)
        cl, cd = p.coefficients(np.linspace(-np.pi, np.pi, 721))
        assert np.all(np.isfinite(cl)) and np.all(cd > 0)
        assert p.reynolds > 0 and p.source


# ---------------------------------------------------------------- CSV errors

GOOD_ROWS = "\n".join(f"{a:g},{0.1 * a:.3f},{0.05 + 0.001 * a * a:.4f}" for a in range(-6, 7))
HEADER = "# reynolds: 70000\n# source: unit test\n"


def _write(tmp_path, text, name="bad.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_good_csv_and_relative_path(tmp_path):
    _write(tmp_path, HEADER + "# n_crit: 9\nalpha_deg,cl,cd\n" + GOOD_ROWS + "\n", "ok.csv")
    p = load_polar("ok.csv", AR, base_dir=tmp_path)
    assert p.metadata["n_crit"] == "9" and p.source == "unit test" and p.name == "ok"
    assert p.alpha_deg.size == 13
    p2 = load_polar(tmp_path / "ok.csv", AR)
    np.testing.assert_array_equal(p2.cl_table, p.cl_table)


def test_cm_column_order_free(tmp_path):
    rows = "\n".join(f"{0.05 + 0.001 * a * a:.4f},{a:g},{0.1 * a:.3f},-0.05" for a in range(-6, 7))
    path = _write(tmp_path, HEADER + "cd,alpha_deg,cl,cm\n" + rows + "\n", "cm.csv")
    p = load_polar(path, AR)
    assert p.cm_table is not None and p.cl_table[0] == pytest.approx(-0.6)


def _rows_with(line_no_in_rows: int, replacement: str) -> str:
    rows = GOOD_ROWS.splitlines()
    rows[line_no_in_rows] = replacement
    return "\n".join(rows)


# header is 2 lines + column line -> row index r is on file line r + 4
BAD_CASES = {
    "unsorted": (HEADER + "alpha_deg,cl,cd\n" + _rows_with(5, "-3.5,0.1,0.05"), 9),
    "duplicated": (HEADER + "alpha_deg,cl,cd\n" + _rows_with(5, "-2,0.1,0.05"), 9),
    "missing_column": (HEADER + "alpha_deg,cl\n" + GOOD_ROWS, 3),
    "unknown_column": (HEADER + "alpha_deg,cl,cd,cx\n" + GOOD_ROWS, 3),
    "non_numeric": (HEADER + "alpha_deg,cl,cd\n" + _rows_with(3, "-3,abc,0.05"), 7),
    "cd_nonpositive": (HEADER + "alpha_deg,cl,cd\n" + _rows_with(2, "-4,0.1,0.0"), 6),
    "wrong_count": (HEADER + "alpha_deg,cl,cd\n" + _rows_with(4, "-2,0.1"), 8),
    "missing_reynolds": ("# source: x\nalpha_deg,cl,cd\n" + GOOD_ROWS, 1),
    "missing_source": ("# reynolds: 7e4\nalpha_deg,cl,cd\n" + GOOD_ROWS, 1),
    "bad_reynolds": ("# reynolds: -5\n# source: x\nalpha_deg,cl,cd\n" + GOOD_ROWS, 1),
    "too_few_rows": (HEADER + "alpha_deg,cl,cd\n0,0.1,0.05\n1,0.2,0.05\n", 5),
    "out_of_range": (HEADER + "alpha_deg,cl,cd\n" + _rows_with(12, "190,0.1,0.05"), 16),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_csv_raises_with_file_and_line(tmp_path, case):
    text, line = BAD_CASES[case]
    path = _write(tmp_path, text, f"{case}.csv")
    with pytest.raises(ConfigError) as info:
        load_polar(path, AR)
    msg = str(info.value)
    assert f"{case}.csv" in msg
    assert f"line {line}:" in msg, msg


def test_bad_ref_name_lists_bundled():
    with pytest.raises(ConfigError) as info:
        load_polar("no_such_polar", AR)
    assert "no_such_polar" in str(info.value) and "d1a_blended" in str(info.value)


def test_missing_path(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_polar("nothing/here.csv", AR, base_dir=tmp_path)


def test_configerror_is_valueerror():
    assert issubclass(ConfigError, ValueError)


# ---------------------------------------------------------------- NeuralFoil (optional)


def test_neuralfoil_generator(tmp_path):
    pytest.importorskip("neuralfoil")
    pytest.importorskip("aerosandbox")
    from ductuav.airfoil.neuralfoil_gen import polar_cli

    out = polar_cli("naca4412", tmp_path / "n.csv", reynolds=7e4, n_crit=9.0, model_size="large")
    p = load_polar(out, AR)
    assert p.metadata["model_size"] == "large" and p.metadata["n_crit"] == "9"
    assert "neuralfoil_version" in p.metadata
    assert 1.0 < p.cl_table.max() < 2.0


def test_neuralfoil_missing_hint(monkeypatch):
    import builtins

    from ductuav.airfoil import neuralfoil_gen

    real_import = builtins.__import__

    def fake_import(name, *args, **kwargs):
        if name in ("neuralfoil", "aerosandbox"):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake_import)
    with pytest.raises(ImportError, match=r"ductuav\[polars\]"):
        neuralfoil_gen.generate_neuralfoil_polar("naca4412")
