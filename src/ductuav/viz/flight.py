"""From a simulated or optimised flight to a rerun recording (thin glue, no physics).

The disk fields shown on the fans are the aero table's at each instant's operating point
(mu, alpha, k), interpolated every ``disk_every``-th step.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from .record import FlightRecord, record_from_columns


def record_from_sim(columns: dict, vehicle, table=None, disk_every: int = 10) -> FlightRecord:
    """A :class:`FlightRecord` from simulator-style columns (``SimResult.columns()``), with
    table disk fields when ``table`` is given (needs airspeed_m_s, alpha_deg, rpm_* columns)."""
    rec = record_from_columns(columns, vehicle)
    if table is None:
        return rec
    idx = np.arange(0, rec.n, max(1, int(disk_every)))
    om_f = np.asarray(columns["rpm_front"], float)[idx] * np.pi / 30.0
    k = np.asarray(columns["rpm_aft"], float)[idx] * np.pi / 30.0 / om_f
    mu = np.asarray(columns["airspeed_m_s"], float)[idx] / (om_f * table.radius)
    alpha = np.radians(np.asarray(columns["alpha_deg"], float)[idx])
    speed, blade_alpha = table.disk_fields(mu, alpha, k, om_f)
    full_s = np.full((rec.n,) + speed.shape[1:], np.nan)
    full_a = np.full_like(full_s, np.nan)
    full_s[idx], full_a[idx] = speed, blade_alpha
    return dataclasses.replace(rec, inflow_speed=full_s, blade_alpha=full_a)


def write_rerun(record: FlightRecord, vehicle, mode: str = "save", path=None,
                disk_every: int = 10) -> Path | None:
    """Log geometry and the flight to rerun: ``mode`` save (to ``path``), spawn or connect."""
    from .rerun_log import (
        close_recording,
        log_flight,
        log_vehicle_geometry,
        make_blueprint,
        open_recording,
    )

    rec = open_recording(mode, path, blueprint=make_blueprint(record.fan_names))
    log_vehicle_geometry(rec, vehicle)
    log_flight(rec, record, vehicle, disk_every=disk_every)
    close_recording(rec)
    return Path(path) if path else None
