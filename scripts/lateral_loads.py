"""Where the rebuilt table's lateral trim comes from: side force and rolling moment per part of
one coupled case, by rotor model, grid and averaging window.

    python scripts/lateral_loads.py [--cases table,uniform,window60,h22,staircase] [--mu 0.1]
                                    [--aoa -30] [--rpm 7000] [--table aero_tables/d1a_default.nc]

Each case is the table's grid point (mu, AoA, k = 1) solved with the table's own case settings
(``table``), then with one change: ``uniform`` a uniform actuator disk (no swirl, no
advancing/retreating asymmetry: the geometry and the grid are mirror-symmetric in y, so every
side force and rolling moment must vanish), ``window60`` a 4x longer averaging window (are
the lateral loads steady or wake scatter?), ``h22`` the 22 mm grid instead of 30 mm,
``staircase`` without wall ghosts (docs/flow_walls.md item 8); ``a+b`` combines
variants. Prints
Fy [N], Mx and Mz [N m] (about the reference point; fans about their hubs) per part and the
vehicle's totals; about 4-6 minutes per case on one core. Results of session 11:
docs/lateral_trim.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import numpy as np

from ductuav.coupling.case import CaseSettings, solve_case
from ductuav.tables import load_table
from ductuav.vehicle import load_vehicle

VARIANTS = {
    "table": {},
    "uniform": {"rotor_model": "uniform"},
    "window60": {"window": 60, "min_updates": 80, "max_updates": 400},
    "h22": {"h": 0.022},
    "staircase": {"wall_ghosts": False},
}


def lateral_row(res) -> dict[str, tuple[float, float, float]]:
    """{owner: (Fy [N], Mx [N m], Mz [N m])} of a CaseResult, and the vehicle's total."""
    rows = {n: (float(F[1]), float(M[0]), float(M[2]))
            for n, F, M in zip(res.fan_names, res.fan_force_b, res.fan_moment_b, strict=True)}
    rows.update({n: (float(F[1]), float(M[0]), float(M[2])) for n, F, M in
                 zip(res.part_names, res.part_force_b, res.part_moment_b, strict=True)})
    rows["total"] = (float(res.force_b[1]), float(res.moment_b[0]), float(res.moment_b[2]))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="table,uniform,window60,h22")
    ap.add_argument("--mu", type=float, default=0.1)
    ap.add_argument("--aoa", type=float, default=-30.0, help="[deg]")
    ap.add_argument("--rpm", type=float, default=7000.0)
    ap.add_argument("--table", default="aero_tables/d1a_default.nc")
    args = ap.parse_args(argv)
    names = args.cases.split(",")
    unknown = [v for n in names for v in n.split("+") if v not in VARIANTS]
    if unknown:
        ap.error(f"--cases: unknown {unknown}; choose from {sorted(VARIANTS)}")
    vehicle = load_vehicle()
    base = CaseSettings(**json.loads(load_table(args.table).attrs["case_settings"]))
    speed = args.mu * args.rpm * np.pi / 30.0 * vehicle.rotor.radius
    print(f"mu {args.mu} (V {speed:.3f} m/s), AoA {args.aoa:g} deg, {args.rpm:g} RPM, k 1")
    rows = {}
    for name in names:
        change = {k: x for v in name.split("+") for k, x in VARIANTS[v].items()}
        s = dataclasses.replace(base, **change)
        res, _ = solve_case(vehicle, args.rpm, args.rpm, speed, np.radians(args.aoa), s,
                            threads=1)
        rows[name] = lateral_row(res)
        print(f"{name}: h {s.h * 1e3:.0f} mm, {s.rotor_model}, window {s.window}, converged "
              f"{res.converged} after {res.n_updates} updates", flush=True)
    owners = list(next(iter(rows.values())))
    print(f"{'Fy [N] / Mx / Mz [N m]':>22s} " + " ".join(f"{n:>24s}" for n in names))
    for o in owners:
        print(f"{o:>22s} " + " ".join("{:+7.3f} /{:+7.3f} /{:+7.3f}".format(*rows[n][o])
                                      for n in names))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
