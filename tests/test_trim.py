"""Trim (Newton, IPOPT, continuation) and the ``trim`` CLI, on the notional table of
test_dynamics (physically signed, not the D1A's numbers)."""

from __future__ import annotations

import json
import warnings
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from ductuav.cli import build_parser
from ductuav.dynamics import find_trim, load_flight_model, optimise_trim, trim_sweep
from ductuav.dynamics.rigid_body import quat_from_euler
from ductuav.errors import ConfigError, ConvergenceError

CASES = [(0.0, 0.0, 0.0), (8.0, 0.0, 0.0), (5.0, np.radians(6.0), 0.0),
         (5.0, 0.0, np.radians(25.0)), (4.0, np.radians(-5.0), np.radians(-15.0))]


@pytest.mark.parametrize("speed,climb,turn", CASES)
def test_trimmed_state_is_steady(model, speed, climb, turn):
    t = find_trim(model, speed, climb, turn)
    assert t.converged and t.residual < 1e-8
    xd = model.xdot(t.state, t.control)
    g = model.g
    assert np.max(np.abs(xd[7:10])) / g < 1e-8          # body accelerations
    assert np.max(np.abs(xd[10:13])) < 1e-8             # angular accelerations [rad/s^2]
    assert np.max(np.abs(xd[13:15])) * model.tau_m / model.omega_max < 1e-8   # motors
    assert abs(t.state[8]) < 1e-8 * max(speed, 1.0)     # no sideslip
    # kinematics: the velocity is the prescribed one, the attitude turns at the turn rate only
    v_n = speed * np.array([np.cos(climb) * np.cos(t.track), np.cos(climb) * np.sin(t.track),
                            -np.sin(climb)])
    assert np.allclose(xd[0:3], v_n, atol=1e-10)
    dq_dpsi = np.asarray(_dq_dpsi(t.phi, t.theta)).ravel()
    assert np.allclose(xd[3:7], dq_dpsi * turn, atol=1e-10)
    assert t.to_dict()["theta_deg"] == pytest.approx(np.degrees(t.theta))


def _dq_dpsi(phi, theta):
    s = ca.SX.sym("s")
    return ca.Function("d", [s], [ca.jacobian(quat_from_euler(phi, theta, s), s)])(0.0)


def test_forward_flight_is_nose_down_and_costs_more(model):
    h = find_trim(model, 0.0)
    f = find_trim(model, 10.0, guess=h)
    assert f.theta < -np.radians(5) and f.rpm_aft > f.rpm_front
    assert f.power_W > h.power_W
    assert abs(h.rpm_front - h.rpm_aft) < 1e-6          # symmetric notional table


def test_failed_trim_raises_with_residuals(model):
    with pytest.raises(ConvergenceError) as ei:
        find_trim(model, 40.0, np.radians(60.0))
    msg = str(ei.value)
    for name in ("du/dt / g", "dq/dt", "sideslip", "last iterate", "omega_cmd_front"):
        assert name in msg
    assert ei.value.result is not None and not ei.value.result.converged


def test_sweep_continuation_and_stop_report(model):
    ok = trim_sweep(model, np.arange(0.0, 6.01, 1.0))
    assert ok.complete and len(ok.results) == 7
    assert all(r.residual < 1e-8 for r in ok.results)
    bad = trim_sweep(model, np.arange(0.0, 30.01, 3.0))
    assert not bad.complete and bad.failed_speed is not None
    assert bad.results[-1].speed < bad.failed_speed
    assert "sweep stopped at V" in bad.error and "RPM limit" in bad.error


def test_optimised_trim_saves_power_with_the_tilt(model):
    newton = find_trim(model, 8.0)
    opt = optimise_trim(model, 8.0)
    assert opt.converged and opt.residual < 1e-8 and opt.method == "ipopt+newton"
    assert opt.power_W <= newton.power_W + 1e-6
    assert abs(opt.tilt) <= model.effectors.tilt_limit + 1e-9
    xd = model.xdot(opt.state, opt.control)
    assert np.max(np.abs(xd[7:13])) < 1e-8


def test_cli_trim_json(table_path, capsys):
    args = build_parser().parse_args(["trim", "--speed", "6", "--climb-deg", "2", "--table",
                                 str(table_path), "--json"])
    assert args.func(args) == 0
    d = json.loads(capsys.readouterr().out)
    for k in ("theta_deg", "rpm_front", "rpm_aft", "power_W", "residual", "converged"):
        assert k in d
    assert d["converged"] and d["residual"] < 1e-8


def test_cli_linearize_exports_the_named_state_space(table_path, tmp_path, capsys):
    """``trim --linearize --state-space F.npz``: A, B, C = I, D = 0 with state and input names
    and SI units; A's eigenvalues are the printed modes'."""
    out = tmp_path / "ss.npz"
    args = build_parser().parse_args(["trim", "--speed", "5", "--table", str(table_path),
                                      "--linearize", "--state-space", str(out), "--json"])
    assert args.func(args) == 0
    d = json.loads(capsys.readouterr().out)
    ss = np.load(out)
    n, m = ss["B"].shape
    assert (n, m) == (11, 5) and ss["A"].shape == (n, n)
    assert np.array_equal(ss["C"], np.eye(n)) and not ss["D"].any()
    assert list(ss["states"])[3:6] == ["u", "v", "w"] and list(ss["state_units"])[3] == "m/s"
    assert list(ss["inputs"])[0] == "omega_cmd_front" and list(ss["input_units"])[2] == "rad"
    lam = np.linalg.eigvals(ss["A"])
    for mode in d["modes"]:
        z = complex(mode["eigenvalue_re"], mode["eigenvalue_im"])
        assert np.min(np.abs(lam - z)) < 1e-9 * max(1.0, abs(z))
    bad = build_parser().parse_args(["trim", "--speed", "5", "--state-space", str(out)])
    with pytest.raises(ConfigError, match="needs --linearize"):
        bad.func(bad)


def test_cli_trim_at_altitude_scales_the_hover_rpm_as_the_isa_density(table_path, capsys):
    """Every table load scales with rho (Omega R)^2, so the hover RPM at 3000 m (ISA,
    0.9091 kg/m^3) is sqrt(1.225 / 0.9091) = 1.1608 times the sea-level one."""
    from ductuav.air import isa_density
    rpm = {}
    for extra in ([], ["--altitude-m", "3000"], ["--density-kg-m3", str(isa_density(3000))]):
        args = build_parser().parse_args(["trim", "--speed", "0", "--table", str(table_path),
                                          "--json", *extra])
        assert args.func(args) == 0
        rpm[len(extra) and extra[0]] = json.loads(capsys.readouterr().out)["rpm_front"]
    assert isa_density(3000) == pytest.approx(0.90912, rel=1e-4)     # ISA table value
    ratio = np.sqrt(1.225 / isa_density(3000))
    assert rpm["--altitude-m"] / rpm[0] == pytest.approx(ratio, rel=1e-6)
    assert rpm["--density-kg-m3"] == pytest.approx(rpm["--altitude-m"], rel=1e-9)


def test_cli_sweep_writes_csv_and_png(table_path, tmp_path, capsys):
    args = build_parser().parse_args(["trim", "--sweep", "0:4:2", "--table", str(table_path),
                                 "--out", str(tmp_path / "sw")])
    assert args.func(args) == 0
    csv = (tmp_path / "sw" / "trim_sweep.csv").read_text().splitlines()
    head = csv[0].split(",")
    assert {"speed_m_s", "theta_deg", "rpm_front", "power_W", "vane_common_deg"} <= set(head)
    assert len(csv) == 4
    assert (tmp_path / "sw" / "trim_sweep.png").stat().st_size > 1000
    assert json.loads((tmp_path / "sw" / "run.json").read_text())["body_lateral"] == "symmetric"


def test_cli_body_lateral_table_is_flown_and_recorded(table_path, tmp_path):
    """``--body-lateral table`` reaches the flight model and run.json says so."""
    args = build_parser().parse_args(["trim", "--sweep", "0:2:2", "--table", str(table_path),
                                      "--body-lateral", "table", "--out", str(tmp_path / "sw")])
    assert args.func(args) == 0
    assert json.loads((tmp_path / "sw" / "run.json").read_text())["body_lateral"] == "table"


def test_shipped_table_is_installed_intact_and_flyable():
    """The default table ships with the package (share/ductuav/aero_tables when pip-installed)
    and the vehicle hovers on it inside the motor limits. The table predates the vehicle
    file's sharp exit edge (duct.exit_radius): loading it warns, naming the mismatch, until it
    is rebuilt (then the hashes match and no warning may come)."""
    from ductuav.dynamics.vehicle_model import StaleTableWarning, default_table_path
    from ductuav.tables import load_table
    from ductuav.vehicle import load_vehicle
    p = default_table_path()
    if load_table(p).attrs["vehicle_sha256"] == load_vehicle().sha256:
        with warnings.catch_warnings():
            warnings.simplefilter("error", StaleTableWarning)
            m = load_flight_model(p)
    else:
        with pytest.warns(StaleTableWarning, match="built for another vehicle file"):
            m = load_flight_model(p)
    t = find_trim(m, 0.0)
    assert t.converged and t.residual < 1e-8
    lo, hi = m.vehicle.motor.rpm_min, m.vehicle.motor.rpm_max
    assert lo < t.rpm_front < hi and lo < t.rpm_aft < hi


@pytest.fixture(scope="module")
def shipped():
    from ductuav.dynamics.vehicle_model import StaleTableWarning
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StaleTableWarning)
        return load_flight_model()


def test_single_point_trim_finds_the_sweeps_trim_on_the_shipped_table(shipped):
    """Every sweep speed re-trimmed alone (cold start, else continued from hover) gives the
    sweep's answer; past the sweep's end the error locates the envelope edge."""
    from ductuav.dynamics.trim import LIMIT_NAMES, EnvelopeError, trim_point
    sw = trim_sweep(shipped, np.arange(0.0, 30.01, 0.5))
    assert len(sw.results) >= 4
    picks = sw.results[:: max(1, len(sw.results) // 5)] + sw.results[-2:]
    for r in picks:
        t = trim_point(shipped, r.speed)
        assert t.converged and t.residual < 1e-9, r.speed
        assert abs(t.theta - r.theta) < 1e-7 and abs(t.phi - r.phi) < 1e-7, r.speed
        assert abs(t.rpm_front - r.rpm_front) < 1e-4 and abs(t.rpm_aft - r.rpm_aft) < 1e-4
    if sw.complete:
        return
    with pytest.raises(EnvelopeError) as ei:
        trim_point(shipped, 30.0)
    d = ei.value.details
    assert d["limiting_constraint"] in LIMIT_NAMES and d["limiting_constraint"] in str(ei.value)
    edge, failed = d["envelope_edge_m_s"], d["first_failed_m_s"]
    assert sw.results[-1].speed <= edge < failed <= edge + 0.011
    assert failed <= sw.failed_speed
    assert d["limit_usage"][d["limiting_constraint"]] == max(d["limit_usage"].values())


@pytest.fixture
def cli_model(model, monkeypatch):
    """The CLI commands fly the session's notional model (no table load per command)."""
    import ductuav.dynamics.vehicle_model as vm
    monkeypatch.setattr(vm, "load_flight_model", lambda *a, **k: model)
    return model


def test_cli_trim_past_the_envelope_says_where_it_ends(cli_model, capsys):
    args = build_parser().parse_args(["trim", "--speed", "30", "--json"])
    from ductuav.cli.args import run_command
    assert run_command(args) == 1
    cap = capsys.readouterr()
    d = json.loads(cap.out)
    assert d["type"] == "EnvelopeError" and d["exit_code"] == 1
    assert 0 < d["envelope_edge_m_s"] < 30 and d["limiting_constraint"] == "motor RPM"
    assert "outside the trimmable envelope" in cap.err and len(cap.err.splitlines()) == 1


def test_cli_envelope_maps_the_region_and_its_edges(cli_model, tmp_path, capsys):
    from ductuav.cli.args import run_command
    from ductuav.dynamics.trim import LIMIT_NAMES
    out = tmp_path / "env"
    args = build_parser().parse_args(["envelope", "--speeds", "0:30:3", "--climbs-deg=-10:10:10",
                                      "--out", str(out), "--no-plots"])
    assert run_command(args) == 0
    text = capsys.readouterr().out
    run = json.loads((out / "run.json").read_text())
    rows = np.genfromtxt(out / "envelope.csv", delimiter=",", names=True)
    assert len(run["edges"]) == 3 and text.count("climb ") == 3
    for e in run["edges"]:
        mine = rows[np.isclose(rows["climb_deg"], e["climb_deg"])]
        ok = mine["trimmed"] > 0.5
        assert ok[0] and not ok[-1]                           # hover trims; 30 m/s does not
        assert np.all(mine["speed_m_s"][ok] <= e["edge_speed_m_s"] + 1e-9)
        assert np.all(mine["speed_m_s"][~ok] >= e["first_failed_m_s"] - 1e-9)
        assert 0 < e["first_failed_m_s"] - e["edge_speed_m_s"] <= 0.011
        assert e["limiting_constraint"] in LIMIT_NAMES
    bad = build_parser().parse_args(["envelope", "--climbs-deg", "0:95:5", "--out",
                                     str(tmp_path / "bad")])
    assert run_command(bad) == 2 and "--climbs-deg" in capsys.readouterr().err


def test_symmetric_body_zeroes_the_body_lateral_channels_only(shipped):
    """``body_lateral="symmetric"`` (the default) sets the body's Fy, Mx, Mz to 0 and leaves
    every other channel, the fans' and ducts' lateral ones included, as the file has it."""
    from ductuav.io import provenance
    from ductuav.tables import load_table
    raw = load_table(shipped.table.source)
    sym = shipped.table
    assert shipped.body_lateral == provenance(shipped)["body_lateral"] == "symmetric"
    zeroed = ("body_Fy", "body_Mx", "body_Mz")
    for i, c in enumerate(raw.channels):
        if c in zeroed:
            assert np.all(sym.data[..., i] == 0.0) and np.any(raw.data[..., i] != 0.0), c
        else:
            assert np.array_equal(sym.data[..., i], raw.data[..., i]), c
    with pytest.raises(ConfigError, match="body_lateral = 'mirror'.*symmetric"):
        load_flight_model(shipped.table.source, body_lateral="mirror")
    ducts = replace(raw, part_names=("front_duct", "aft_duct"))   # a table with no body
    assert ducts.with_symmetric_body() is ducts


def test_with_a_symmetric_body_the_level_trim_banks_little(shipped):
    """Without the body's broken-symmetry side force the 10 m/s level trim flies within 5 deg
    of wings level on common vanes within 3 deg (the ducts' lateral loads, under 1.2 N, are
    what is left to trim). The table's body loads stay available (``body_lateral="table"``;
    on the 30 mm table that trim banks -26 deg on 16.6 deg of common vane,
    docs/lateral_trim.md)."""
    from ductuav.dynamics.trim import trim_point
    t = trim_point(shipped, 10.0)
    assert t.converged and abs(np.degrees(t.phi)) < 5.0 and abs(np.degrees(t.vane_common)) < 3.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        raw = load_flight_model(shipped.table.source, body_lateral="table")
    assert raw.body_lateral == "table"
    assert trim_point(raw, 10.0).converged
