"""Replay a simulator results CSV in rerun: vehicle geometry, pose, trail, force arrows,
(optional) disk fields and the time series.

    python viz/replay.py RESULTS.csv --save out.rrd      # write a recording
    python viz/replay.py RESULTS.csv --spawn             # start a viewer
    python viz/replay.py RESULTS.csv --connect [URL]     # to a running viewer

Disk fields (inflow speed [m/s], blade AoA [rad], each (N, nfan, nr, npsi)) can come from an
.npz next to the CSV: ``--disk-fields fields.npz`` with arrays ``inflow_speed``, ``blade_alpha``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

from ductuav.errors import ConfigError
from ductuav.vehicle import load_vehicle
from ductuav.viz.record import load_results_csv
from ductuav.viz.rerun_log import (
    FORCE_SCALE,
    close_recording,
    log_flight,
    log_vehicle_geometry,
    make_blueprint,
    open_recording,
)


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description="Replay a ductuav results CSV in rerun.")
    ap.add_argument("results", type=Path, help="results CSV (units in the column names)")
    dest = ap.add_mutually_exclusive_group()
    dest.add_argument("--save", type=Path, metavar="OUT.rrd", help="write a .rrd file")
    dest.add_argument("--spawn", action="store_true", help="start a viewer (default)")
    dest.add_argument("--connect", nargs="?", const="", metavar="URL",
                      help="connect to a running viewer (default address)")
    ap.add_argument("--vehicle", type=Path, default=None,
                    help="vehicle TOML (default: the bundled D1A)")
    ap.add_argument("--disk-fields", type=Path, default=None, metavar="FIELDS.npz",
                    help="npz with inflow_speed [m/s] and blade_alpha [rad], (N, nfan, nr, npsi)")
    ap.add_argument("--force-scale", type=float, default=FORCE_SCALE,
                    help=f"arrow length per force [m/N] (default {FORCE_SCALE})")
    ap.add_argument("--disk-every", type=int, default=10, help="log disk meshes every k-th step")
    ap.add_argument("--trail-every", type=int, default=10, help="update the trail every k-th step")
    return ap.parse_args(argv)


def load_disk_fields(record, path: Path):
    with np.load(path) as z:
        extra = {k: z[k] for k in ("inflow_speed", "blade_alpha") if k in z}
    if not extra:
        raise ConfigError(f"{path}: holds neither 'inflow_speed' nor 'blade_alpha'")
    return dataclasses.replace(record, **extra)


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        vehicle = load_vehicle(args.vehicle)
        record = load_results_csv(args.results, vehicle)
        if args.disk_fields is not None:
            record = load_disk_fields(record, args.disk_fields)
    except ConfigError as exc:
        print(f"replay: {exc}", file=sys.stderr)
        return 2
    if args.save is not None:
        mode, where = "save", {"path": args.save}
    elif args.connect is not None:
        mode, where = "connect", {"url": args.connect or None}
    else:
        mode, where = "spawn", {}
    rec = open_recording(mode, blueprint=make_blueprint(record.fan_names), **where)
    log_vehicle_geometry(rec, vehicle)
    log_flight(rec, record, vehicle, force_scale=args.force_scale, disk_every=args.disk_every,
               trail_every=args.trail_every)
    close_recording(rec)
    if args.save is not None:
        print(f"wrote {args.save} ({args.save.stat().st_size / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
