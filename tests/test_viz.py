"""ductuav.viz: the FlightRecord contract, the results-CSV reader, rerun logging (written to a
temporary .rrd and read back with ``rerun.chunk.RrdReader``) and the report figures."""

from __future__ import annotations

import numpy as np
import pytest

from ductuav.errors import ConfigError
from ductuav.record import (
    RPM_PER_RAD_S,
    FlightRecord,
    euler_to_quat,
    load_results_csv,
    quat_to_dcm,
    quat_to_euler,
    record_columns,
    record_from_columns,
)
from ductuav.rotor.disk import disk_grid
from ductuav.vehicle import load_vehicle

NR, NPSI = 16, 128


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def synthetic_record(n: int = 50, dt: float = 0.05, disks: bool = True) -> FlightRecord:
    """Climbing at 1 m/s north-forward while pitching nose down to -10 deg; known fan forces."""
    t = np.arange(n) * dt
    theta = np.radians(-10.0) * t / t[-1]
    quat = euler_to_quat(0.0 * t, theta, 0.0 * t)
    pos = np.column_stack([2.0 * t, 0.0 * t, -1.0 * t])
    vel = np.column_stack([2.0 + 0 * t, 0 * t, 0.1 * t])
    rates = np.column_stack([0 * t, np.gradient(theta, t), 0 * t])
    F = np.zeros((n, 2, 3))
    F[:, 0] = np.column_stack([0.3 + 0.1 * t, 0.05 * t, -(9.0 + t)])
    F[:, 1] = np.column_stack([0.2 + 0 * t, -0.05 * t, -(8.5 + 0.5 * t)])
    omega = np.column_stack([7000 + 100 * t, 6900 + 50 * t]) / RPM_PER_RAD_S
    kw = {}
    if disks:
        g = disk_grid(0.01905, 0.119, NR, NPSI)
        psi = g.psi
        base = 10 + 30 * (g.r[:, None] / 0.119) + 0 * psi
        kw["inflow_speed"] = np.broadcast_to(
            base + 2 * np.sin(psi) * t[:, None, None, None], (n, 2, NR, NPSI)).copy()
        kw["blade_alpha"] = np.radians(5 + 3 * np.sin(psi)[None, None, None, :]
                                       * np.ones((n, 2, NR, 1)))
    return FlightRecord(t=t, pos_n=pos, quat_nb=quat, vel_b=vel, rates_b=rates, fan_force_b=F,
                        body_force_b=np.column_stack([-0.5 - 0 * t, 0 * t, -0.2 * t]),
                        omega=omega, power_W=300 + 10 * t, fan_names=("front", "aft"),
                        effectors=np.column_stack([theta, 0 * t]),
                        effector_names=("vane_common_rad", "vane_diff_rad"),
                        series={"climb_rate_m_s": 1.0 + 0 * t}, **kw)


# ---------------------------------------------------------------------- record + CSV
def test_quaternion_helpers_round_trip():
    rng = np.random.default_rng(1)
    e = rng.uniform([-1, -1.2, -3], [1, 1.2, 3], size=(20, 3))
    q = euler_to_quat(*e.T)
    np.testing.assert_allclose(quat_to_euler(q), e, atol=1e-12)
    # pitch up: the body x axis points up (-z_n) in NED
    R = quat_to_dcm(euler_to_quat(0.0, np.radians(90.0), 0.0))
    np.testing.assert_allclose(R @ [1, 0, 0], [0, 0, -1], atol=1e-12)


def test_record_rejects_bad_shapes():
    rec = synthetic_record(10, disks=False)
    with pytest.raises(ConfigError, match="fan_force_b"):
        FlightRecord(**{**rec.__dict__, "fan_force_b": np.zeros((10, 3, 3))})
    with pytest.raises(ConfigError, match="unit quaternion"):
        FlightRecord(**{**rec.__dict__, "quat_nb": 2 * rec.quat_nb})


def _write_csv(path, cols):
    names = list(cols)
    arr = np.column_stack([cols[k] for k in names])
    np.savetxt(path, arr, delimiter=",", header=",".join(names), comments="")


def _sim_columns(n=20):
    t = np.arange(n) * 0.1
    z = np.zeros(n)
    return {"time_s": t, "north_m": t, "east_m": z, "down_m": -0.5 * t, "roll_deg": z,
            "pitch_deg": -5 + z, "yaw_deg": 30 + z, "u_m_s": 1 + z, "v_m_s": z, "w_m_s": z,
            "p_dps": z, "q_dps": 2 + z, "r_dps": z, "rpm_front": 7000 + z, "rpm_aft": 6900 + z,
            "rpm_cmd_front": 7000 + z, "vane_common_deg": 3 + z, "tilt_deg": 5 + z,
            "thrust_front_N": 9 + z, "thrust_aft_N": 8 + z, "power_W": 350 + z,
            "airspeed_m_s": 1.2 + z}


def test_csv_reader_uses_present_columns(tmp_path, vehicle):
    p = tmp_path / "results.csv"
    _write_csv(p, _sim_columns())
    rec = load_results_csv(p, vehicle)
    assert rec.fan_names == ("front", "aft") and rec.n == 20
    np.testing.assert_allclose(np.degrees(rec.euler()[0]), [0, -5, 30], atol=1e-9)
    np.testing.assert_allclose(rec.rates_b[0], [0, np.radians(2), 0])
    np.testing.assert_allclose(rec.omega[3] * RPM_PER_RAD_S, [7000, 6900])
    tilt = np.radians(5)
    np.testing.assert_allclose(rec.fan_force_b[0, 0], 9 * np.array([np.sin(tilt), 0,
                                                                   -np.cos(tilt)]))
    assert rec.effector_names == ("vane_common_rad", "tilt_rad")     # SI inside
    np.testing.assert_allclose(rec.effectors[0], np.radians([3, 5]))
    np.testing.assert_allclose(rec.series["omega_cmd_front_rad_s"], 7000 / RPM_PER_RAD_S)
    assert "thrust_front_N" in rec.series
    np.testing.assert_allclose(rec.airspeed, 1.2)
    np.testing.assert_allclose(rec.altitude[-1], 0.95)


@pytest.mark.parametrize("drop", ["down_m", "pitch_deg", "time_s"])
def test_csv_missing_required_column_names_file_and_column(tmp_path, drop):
    cols = _sim_columns()
    cols.pop(drop)
    p = tmp_path / "bad_results.csv"
    _write_csv(p, cols)
    with pytest.raises(ConfigError) as exc:
        load_results_csv(p)
    assert "bad_results.csv" in str(exc.value) and f"'{drop}'" in str(exc.value)


def test_csv_quaternion_columns(tmp_path):
    cols = _sim_columns(5)
    for k in ("roll_deg", "pitch_deg", "yaw_deg"):
        cols.pop(k)
    q = euler_to_quat(0.1, 0.2, 0.3)
    for i in range(4):
        cols[f"q{i}"] = q[i] + 0 * cols["time_s"]
    p = tmp_path / "q.csv"
    _write_csv(p, cols)
    np.testing.assert_allclose(load_results_csv(p).euler()[2], [0.1, 0.2, 0.3], atol=1e-9)


def test_record_columns_round_trip_in_display_units(tmp_path, vehicle):
    """The file boundary: record_columns writes degrees/RPM named in the columns, reading them
    back gives the SI record again."""
    rec = synthetic_record(disks=False)
    cols = record_columns(rec)
    assert list(cols)[:13] == ["time_s", "north_m", "east_m", "down_m", "roll_deg",
                               "pitch_deg", "yaw_deg", "u_m_s", "v_m_s", "w_m_s", "p_dps",
                               "q_dps", "r_dps"]
    np.testing.assert_allclose(cols["rpm_front"][-1], 7000 + 100 * rec.t[-1], rtol=1e-12)
    np.testing.assert_allclose(cols["vane_common_deg"][-1], -10.0, rtol=1e-12)
    np.testing.assert_allclose(cols["pitch_deg"][-1], -10.0, rtol=1e-12)
    back = record_from_columns(cols, vehicle)
    for name in ("pos_n", "quat_nb", "vel_b", "rates_b", "fan_force_b", "body_force_b",
                 "omega", "power_W", "effectors"):
        np.testing.assert_allclose(getattr(back, name), getattr(rec, name), rtol=1e-12,
                                   atol=1e-12, err_msg=name)
    assert back.effector_names == rec.effector_names
    np.testing.assert_allclose(back.series["climb_rate_m_s"], 1.0)


# ---------------------------------------------------------------------- rerun round trip
def _read_rrd(path) -> dict[str, list]:
    """entity path -> list of (static, record batch as a python dict)."""
    from rerun.chunk import RrdReader

    out: dict[str, list] = {}
    for chunk in RrdReader(path).stream().to_chunks():
        out.setdefault(chunk.entity_path.lstrip("/"), []).append(
            (chunk.is_static, chunk.to_record_batch().to_pydict()))
    return out


def _at_time(chunks, component: str, t: float):
    """The value of a temporal component at time t [s] (exact row)."""
    for static, d in chunks:
        if static or component not in d:
            continue
        for k, tv in enumerate(d["time"]):
            if abs(tv.total_seconds() - t) < 1e-9:
                return np.asarray(d[component][k])
    raise KeyError(f"{component} at t = {t}")


def _static(chunks, component: str):
    for static, d in chunks:
        if static and component in d:
            return np.asarray(d[component][-1])
    raise KeyError(component)


def test_rerun_recording_round_trip(tmp_path, vehicle):
    from ductuav.viz.rerun_log import (
        close_recording,
        fan_force_parts,
        log_flight,
        log_vehicle_geometry,
        make_blueprint,
        open_recording,
    )

    rec = synthetic_record(50)
    path = tmp_path / "flight.rrd"
    stream = open_recording("save", path, blueprint=make_blueprint(rec.fan_names))
    log_vehicle_geometry(stream, vehicle)
    scale = 0.02
    log_flight(stream, rec, vehicle, force_scale=scale, disk_every=10)
    close_recording(stream)
    assert path.stat().st_size > 0
    ents = _read_rrd(path)
    for p in ("world", "world/vehicle", "world/vehicle/fan_front/force",
              "world/vehicle/fan_aft/force", "world/vehicle/fan_front/hub/duct",
              "world/vehicle/fan_front/hub/disk_inflow", "world/vehicle/fuselage",
              "world/trail", "series/rpm/front", "series/altitude/height",
              "series/attitude/pitch", "series/effectors/vane_common_deg",
              "series/extra/climb_rate_m_s"):
        assert p in ents, p

    k = 20  # t = 1.0 s
    t1 = float(rec.t[k])
    assert abs(t1 - 1.0) < 1e-12
    vec = _at_time(ents["world/vehicle/fan_front/force"], "Arrows3D:vectors", t1)
    assert vec.shape == (2, 3)
    thrust, inplane = fan_force_parts(rec, vehicle)
    np.testing.assert_allclose(vec.sum(axis=0), rec.fan_force_b[k, 0] * scale, rtol=1e-6)
    np.testing.assert_allclose(vec[0], thrust[k, 0] * scale, rtol=1e-6)
    np.testing.assert_allclose(vec[0], [0, 0, rec.fan_force_b[k, 0, 2] * scale], atol=1e-7)
    rpm = _at_time(ents["series/rpm/front"], "Scalars:scalars", t1)
    np.testing.assert_allclose(rpm, [rec.omega[k, 0] * RPM_PER_RAD_S])
    h = _at_time(ents["series/altitude/height"], "Scalars:scalars", t1)
    np.testing.assert_allclose(h, [1.0], rtol=1e-12)
    tr = _at_time(ents["world/vehicle"], "Transform3D:translation", t1)
    np.testing.assert_allclose(tr.ravel(), rec.pos_n[k], rtol=1e-6)
    q = _at_time(ents["world/vehicle"], "Transform3D:quaternion", t1)
    np.testing.assert_allclose(np.ravel(q), rec.quat_nb[k, [1, 2, 3, 0]], rtol=1e-6, atol=1e-7)
    # disk colours only every 10th step, one per mesh vertex
    disk = ents["world/vehicle/fan_front/hub/disk_inflow"]
    times = sorted(tv.total_seconds() for s, d in disk if not s for tv in d["time"])
    np.testing.assert_allclose(times, rec.t[::10])
    nvert = _static(disk, "Mesh3D:vertex_positions").shape[0]
    assert nvert == (NR + 1) * NPSI
    assert _at_time(disk, "Mesh3D:vertex_colors", t1).shape == (nvert,)
    with pytest.raises(KeyError):
        _at_time(disk, "Mesh3D:vertex_colors", float(rec.t[5]))


def test_open_recording_rejects_bad_mode(tmp_path):
    from ductuav.viz.rerun_log import open_recording

    with pytest.raises(ConfigError, match="mode"):
        open_recording("file", tmp_path / "x.rrd")
    with pytest.raises(ConfigError, match="path"):
        open_recording("save")


def test_disk_mesh_follows_the_grid_convention(vehicle):
    from ductuav.viz.rerun_log import cells_to_corners, disk_mesh

    g = disk_grid(vehicle.rotor.hub_radius, vehicle.rotor.radius, NR, NPSI)
    for spin in (1, -1):
        V, T = disk_mesh(g, spin)
        j = NPSI // 4  # psi = 90 deg: the advancing side, -s y_h
        np.testing.assert_allclose(V[NR * NPSI + j], [0, -spin * g.r_edges[-1], 0], atol=1e-12)
        assert T.max() == V.shape[0] - 1
    f = np.arange(NR * NPSI, dtype=float).reshape(NR, NPSI)
    c = cells_to_corners(f)
    assert c.shape == (NR + 1, NPSI)
    np.testing.assert_allclose(c[0, 1], 0.5 * (f[0, 0] + f[0, 1]))


# ---------------------------------------------------------------------- report figures
def _png_ok(path, min_px=300):
    import matplotlib.image as mpimg

    assert path.stat().st_size > 5000
    img = mpimg.imread(path)
    assert img.shape[0] >= min_px and img.shape[1] >= min_px
    assert np.std(img[..., :3]) > 0.01  # not a blank canvas


def test_report_figures(tmp_path, vehicle):
    from ductuav.viz import report

    rec = synthetic_record(50)
    g = disk_grid(vehicle.rotor.hub_radius, vehicle.rotor.radius, NR, NPSI)
    p = report.plot_disk_fields(tmp_path / "disk.png", g, rec.inflow_speed[-1],
                                rec.blade_alpha[-1], ["front fan", "aft fan"],
                                spins=[f.spin for f in vehicle.fans])
    _png_ok(p)
    x = np.linspace(-0.6, 0.6, 48)
    y = np.linspace(-0.3, 0.3, 24)
    z = np.linspace(-0.4, 0.8, 40)
    X, Z = np.meshgrid(x, z, indexing="ij")
    w = 15 * np.exp(-((np.abs(X) - 0.22) ** 2) / 0.01) * (Z > 0)
    slices = {"x": x, "y": y, "z": z, "y_xz": 0.0, "z_xy": -0.05,
              "xz": {"u": 0 * X, "v": 0 * X, "w": w, "p": -50 * np.exp(-Z**2 / 0.01)},
              "xy": {"u": np.zeros((48, 24)), "v": np.zeros((48, 24)),
                     "w": np.ones((48, 24)), "p": np.zeros((48, 24))}}
    _png_ok(report.plot_flow_slices(tmp_path / "flow.png", slices))
    _png_ok(report.plot_time_histories(tmp_path / "hist.png", rec))
    rows = [{"label": "hover thrust 7000 RPM", "unit": "N", "ours": 18.5, "thesis": 19.1,
             "experiment": 18.0},
            {"label": "hover power", "unit": "W", "ours": 330, "thesis": 350,
             "experiment": None}]
    _png_ok(report.plot_validation_bars(tmp_path / "bars.png", rows))
    md = report.write_markdown_summary(tmp_path / "summary.md", {
        "Validation": rows, "Figures": tmp_path / "bars.png", "Notes": "synthetic data"})
    text = md.read_text()
    assert "| hover thrust 7000 RPM |" in text and "![Figures](bars.png)" in text
    assert "synthetic data" in text


def test_validation_bars_rejects_bad_rows(tmp_path):
    from ductuav.viz import report

    with pytest.raises(ConfigError, match="ours"):
        report.plot_validation_bars(tmp_path / "b.png", [{"label": "x", "thesis": 1.0}])


def test_replay_cli_writes_a_recording_with_its_blueprint(tmp_path, capsys):
    from rerun.chunk import RrdReader

    from ductuav.cli import main

    csv_path = tmp_path / "results.csv"
    _write_csv(csv_path, _sim_columns())
    out = tmp_path / "replay.rrd"
    assert main(["replay", str(csv_path), "--save", str(out)]) == 0
    ents = _read_rrd(out)
    assert "world/vehicle" in ents and "series/rpm/aft" in ents
    np.testing.assert_allclose(_at_time(ents["series/rpm/aft"], "Scalars:scalars", 0.5),
                               [6900.0])
    assert len(RrdReader(out).blueprints()) == 1
    bad = tmp_path / "bad.csv"
    cols = _sim_columns()
    cols.pop("u_m_s")
    _write_csv(bad, cols)
    capsys.readouterr()
    assert main(["replay", str(bad), "--save", str(tmp_path / "x.rrd")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(bad) in err[0] and "u_m_s" in err[0]
