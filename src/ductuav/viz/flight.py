"""From a simulated or optimised flight to a rerun recording (thin glue, no physics).

The disk fields shown on the fans are the aero table's at each instant's operating point
(mu, alpha, k), interpolated every ``disk_every``-th step.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..record import FlightRecord


def with_disk_fields(record: FlightRecord, table, disk_every: int = 10) -> FlightRecord:
    """The record with the aero table's disk fields at every ``disk_every``-th step's operating
    point (needs the series ``alpha_rad``; airspeed from :attr:`FlightRecord.airspeed`)."""
    if "alpha_rad" not in record.series:
        raise ConfigError(f"{record.source}: no 'alpha_rad' series for the table's disk fields")
    idx = np.arange(0, record.n, max(1, int(disk_every)))
    om_f = record.omega[idx, 0]
    k = record.omega[idx, 1] / om_f
    mu = record.airspeed[idx] / (om_f * table.radius)
    alpha = record.series["alpha_rad"][idx]
    speed, blade_alpha = table.disk_fields(mu, alpha, k, om_f)
    full_s = np.full((record.n,) + speed.shape[1:], np.nan)
    full_a = np.full_like(full_s, np.nan)
    full_s[idx], full_a[idx] = speed, blade_alpha
    return dataclasses.replace(record, inflow_speed=full_s, blade_alpha=full_a)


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
