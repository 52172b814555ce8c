"""Check an aero table against direct coupled solves at random off-grid points (issue 4).

    python scripts/check_table.py [aero_tables/d1a_default.nc] [--n 8] [--seed 1]

Each point draws mu in [0.02, 0.25], AoA in [-30, +20] deg, k in the table's range and a
front RPM in [5000, 8500] (so the RPM-free scaling is checked too), solves the coupled case
with the table's own case settings, and compares thrust per fan (error as a share of the
hover thrust at that RPM), lift, drag and pitching moment (relative to the vehicle weight x
fan spacing). Prints a table and the median / max errors.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from ductuav.coupling.case import CaseSettings, solve_case
from ductuav.coupling.result import lift_drag
from ductuav.flow.solver import DEFAULT_THREADS
from ductuav.tables import load_table
from ductuav.vehicle import load_vehicle


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("table", nargs="?", default="aero_tables/d1a_default.nc")
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    tab = load_table(args.table)
    v = load_vehicle()
    settings = CaseSettings(**json.loads(tab.attrs["case_settings"]))
    rng = np.random.default_rng(args.seed)
    R = v.rotor.radius
    span = np.ptp([f.position[0] for f in v.fans])
    W = v.mass.mass * 9.80665
    kmin, kmax = float(tab.k[0]), float(tab.k[-1])
    errs = []
    print(f"{'mu':>5s} {'aoa':>6s} {'k':>5s} {'rpm':>6s} | {'T_f tab/dir':>13s} "
          f"{'T_a tab/dir':>13s} {'lift tab/dir':>13s} {'drag tab/dir':>13s} "
          f"{'M_y tab/dir':>15s}")
    for _ in range(args.n):
        mu = rng.uniform(0.02, 0.25)
        aoa = np.radians(rng.uniform(-30, 20))
        k = rng.uniform(kmin, kmax)
        rpm = rng.uniform(5000, 8500)
        om = rpm * np.pi / 30
        V = mu * om * R
        direct, _ = solve_case(v, rpm, k * rpm, V, aoa, settings, threads=DEFAULT_THREADS)
        u, w = V * np.cos(aoa), V * np.sin(aoa)
        L = tab.loads(u, w, om, k * om)
        F = np.array([L["Fx"], L["Fy"], L["Fz"]], dtype=float)
        lift, drag = lift_drag(F, aoa)
        Tt = [-float(L[f"{f}_Fz"]) for f in tab.fan_names]
        T_hover = -float(tab.loads(0.0, 0.0, om, om)[f"{tab.fan_names[0]}_Fz"])
        e = {
            "thrust": max(abs(Tt[i] - direct.thrust[i]) for i in range(2)) / T_hover,
            "lift": abs(lift - direct.lift) / W,
            "drag": abs(drag - direct.drag) / W,
            "pitch": abs(float(L["My"]) - direct.pitch_moment) / (W * span),
        }
        errs.append(e)
        print(f"{mu:5.3f} {np.degrees(aoa):6.1f} {k:5.3f} {rpm:6.0f} | "
              f"{Tt[0]:6.2f}/{direct.thrust[0]:6.2f} {Tt[1]:6.2f}/{direct.thrust[1]:6.2f} "
              f"{lift:6.2f}/{direct.lift:6.2f} {drag:6.2f}/{direct.drag:6.2f} "
              f"{float(L['My']):7.3f}/{direct.pitch_moment:7.3f}  conv {direct.converged}",
              flush=True)
    for key, label in (("thrust", "thrust error / hover thrust"), ("lift", "lift error / W"),
                       ("drag", "drag error / W"), ("pitch", "M_y error / (W x spacing)")):
        x = np.array([e[key] for e in errs])
        print(f"{label:30s} median {np.median(x):6.1%}  max {np.max(x):6.1%}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
