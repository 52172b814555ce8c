"""JSBSim export (issue 20): the exported aircraft against the flight model it was written from.

The exporter needs nothing beyond ductuav; flying needs the ``jsbsim`` package (in the test
extra), so those tests are skipped only where it is not installed. All on the shipped table
(stale for today's vehicle file: the StaleTableWarning is expected; it is the table to export).
"""

import importlib.util
import json
import warnings

import numpy as np
import pytest

from ductuav.errors import ConfigError

TRIM_SPEEDS = (0.0, 5.0, 10.0)
DT = 0.005


@pytest.fixture(scope="module")
def shipped_model():
    from ductuav.dynamics.vehicle_model import StaleTableWarning, load_flight_model
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StaleTableWarning)
        return load_flight_model()


@pytest.fixture(scope="module")
def aircraft(shipped_model, tmp_path_factory):
    from ductuav.export.jsbsim import write_aircraft
    out = tmp_path_factory.mktemp("jsbsim") / "ac"
    write_aircraft(shipped_model, out)
    return out


def test_spline_basis_reproduces_the_table_interpolant(shipped_model):
    """The exported truncated-power spline is the table's casadi B-spline (round-off)."""
    from ductuav.export.jsbsim import spline_error
    assert spline_error(shipped_model.table, n=500) < 1e-7


def test_export_layout_and_readme(aircraft):
    rec = json.loads((aircraft / "ductuav_jsbsim.json").read_text())
    d = aircraft / "aircraft" / rec["name"]
    for f in (f"{rec['name']}.xml", "aero_tables.xml", "reactions.xml", "README.md"):
        assert (d / f).is_file(), f
    readme = (d / "README.md").read_text()
    assert "## Approximations" in readme and "Saturations" in readme
    assert not list(aircraft.parent.glob(".ac.*")), "temporary sibling left behind"


def test_export_bad_input_is_one_line_error(aircraft, tmp_path, capsys):
    from ductuav.cli import main
    from ductuav.export.jsbsim import ExportOptions
    with pytest.raises(ConfigError, match="name"):
        ExportOptions(name="bad name/x")
    rc = main(["export", "jsbsim", "--out", str(aircraft)])     # exists, not empty
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.count("\n") == 0 and "not empty" in err


# --- flown in JSBSim ---------------------------------------------------------------------------
needs_jsbsim = pytest.mark.skipif(importlib.util.find_spec("jsbsim") is None,
                                  reason="the jsbsim package is not installed (test extra)")


@needs_jsbsim
@pytest.mark.parametrize("speed", TRIM_SPEEDS)
def test_trim_cross_check(shipped_model, aircraft, speed):
    """JSBSim's accelerations at our trim state vanish: 0.01 m/s^2 (0.1 % g), 0.01 rad/s^2."""
    from ductuav.export.jsbsim_fly import check_trim
    c = check_trim(shipped_model, aircraft, speed)
    assert c.trim.converged
    assert c.linear_max < 0.01, c.jsbsim
    assert c.angular_max < 0.01, c.jsbsim


@needs_jsbsim
def test_off_trim_accelerations_agree(shipped_model, aircraft):
    """Away from trim (rates, sideslip, vanes, tilt): the same accelerations as ours."""
    from ductuav.dynamics.rigid_body import RATE, VEL
    from ductuav.dynamics.trim import trim_point
    from ductuav.export.jsbsim_fly import accelerations, load_fdm, set_state
    tr = trim_point(shipped_model, 5.0)
    x, u = tr.state.copy(), tr.control.copy()
    x[7:13] += [1.0, 0.5, 0.7, 0.2, -0.3, 0.25]
    u[2:5] += [0.05, -0.04, np.radians(4.0)]
    fdm = load_fdm(aircraft, DT)
    set_state(fdm, x, u, rho=shipped_model.rho)
    xd = shipped_model.xdot(x, u)
    ours = np.concatenate([xd[VEL], xd[RATE]])
    assert np.max(np.abs(ours)) > 0.5            # a real test: far from balance
    np.testing.assert_allclose(accelerations(fdm), ours, atol=0.01)


def _doublet(model, aircraft, speed, amplitude_rpm, duration=5.0):
    from ductuav.dynamics.simulate import Doublet, control_history, simulate
    from ductuav.dynamics.trim import trim_point
    from ductuav.export.jsbsim_fly import compare, fly
    tr = trim_point(model, speed)
    sig = [Doublet("rpm_differential", 1.0, amplitude_rpm * np.pi / 30.0, 1.0)]
    sim = simulate(model, tr.state, tr.control, duration, DT, signals=sig)
    run = fly(aircraft, tr.state, control_history(tr.control, sig, sim.t), DT,
              rho=model.rho)
    return compare(run, sim)


@needs_jsbsim
@pytest.mark.parametrize("speed,duration", [(0.0, 5.0), (5.0, 5.0), (10.0, 3.0)])
def test_pitch_doublet_matches_simulate(shipped_model, aircraft, speed, duration):
    """+/-2 RPM differential doublet (1 s from t = 1 s) from the hover, 5 and 10 m/s trims, dt
    5 ms: body rates, pitch and attitude (the rotation between the two) within 2 % of their
    peak response (`scripts/jsbsim_crosscheck.py` prints them). The open-loop vehicle
    diverges: from hover it drifts backwards, at 5 m/s it rolls to about 60 deg in 5 s, and at
    10 m/s it tumbles (roll rate 2.7 rad/s at 3 s, 11 rad/s at 4 s, into rearward flight
    through the mirrored lookup), where the two integrators' round-off grows with the motion
    and says nothing of the export: on the session-15 table the 10 m/s errors are 0.16 % of
    the peaks up to 3 s and 4 % at 5 s (with the body's lateral loads as tabulated, whose
    trim tumbles differently, 0.7 % at 3 s and 1.6 % at 5 s). So 10 m/s is compared over its
    first 3 s;
    the attitude as one rotation (phi and psi alone are ill-defined near theta = 90 deg)."""
    err = _doublet(shipped_model, aircraft, speed, 2.0, duration)
    for k in ("p", "q", "r", "theta", "attitude"):
        assert err[k] < 0.02, (k, err)


@needs_jsbsim
def test_cli_jsbsim_run(aircraft, tmp_path):
    """``ductuav jsbsim run`` (a 0.5 s scenario) end to end."""
    from ductuav.cli import main
    sc = tmp_path / "s.toml"
    sc.write_text('[scenario]\nname = "s"\nduration_s = 0.5\ndt_s = 0.005\n[initial]\n'
                  'speed_m_s = 5.0\n[[input]]\nchannel = "rpm_front"\nkind = "step"\n'
                  'time_s = 0.1\namplitude_rpm = 20.0\n')
    out = tmp_path / "run"
    assert main(["jsbsim", "run", str(sc), "--aircraft", str(aircraft), "--out", str(out),
                 "--compare"]) == 0
    rows = (out / "results_jsbsim.csv").read_text().splitlines()
    assert len(rows) == 1 + 101
    rec = json.loads((out / "run.json").read_text())
    assert rec["steps"] == 100
    assert max(rec["error_over_peak"][k] for k in ("p", "q", "theta")) < 0.02
