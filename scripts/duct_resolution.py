"""Grid-resolution series of the duct through-flow in edgewise flight (docs/edgewise_lift.md
section 7): does resolving the duct lip bring the edgewise lift the thesis measured?

    python scripts/duct_resolution.py [--geometry ducts|fuselage] [--h-mm 22 16 12 8]
        [--speeds 18.3] [--rpm 6000] [--margin 0.5] [--json out.json]

Per grid h: hover in free air, then each speed at AoA 0 warm-started along the speeds (free
air, a box with ``--margin`` x the default margins so that fine grids fit the machine).
``ducts``: ONE ducted fan (the front fan at the reference point, its duct ring alone, issue 3
item 6); ``fuselage``: the D1A. Prints per case the fan thrust T, total lift L, each part's
lift (+ up), drag D, pitching moment M_y, and per fan on the plane 1.5 h above the rotor (where
the BET samples its inflow): the mass flow mdot and the total pressure of the inflowing air
relative to the freestream's, dp0 / q (0: ideal ram recovery; ``ductuav.coupling.duct_flow``).
``--json`` keeps the finished rows (atomic write after each case) and a rerun skips the grids
already done, so an interrupted series resumes. Runs on DEFAULT_THREADS threads.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from ductuav.coupling.case import CaseSettings, case_grid, solve_case
from ductuav.coupling.duct_flow import duct_flow, single_fan
from ductuav.coupling.result import lift_drag
from ductuav.flow.grid import FREE_MARGINS
from ductuav.flow.solver import DEFAULT_THREADS
from ductuav.io import write_text_atomic
from ductuav.vehicle import load_vehicle


def run_grid(vehicle, geometry, h, speeds, rpm, margins, threads, max_updates):
    """Rows (dicts) of one grid: hover, then the speeds warm-started in turn."""
    s = CaseSettings(h=h, geometry=geometry, max_updates=max_updates)
    grid = case_grid(vehicle, s, margins)
    rows, state = [], None
    for V in [0.0, *speeds]:
        t0 = time.perf_counter()
        res, state = solve_case(vehicle, rpm, rpm, V, 0.0, s, warm_state=state,
                                threads=threads, margins=margins)
        flow = duct_flow(grid, state, vehicle, V)
        q = 0.5 * 1.225 * V * V
        rows.append({
            "h_mm": h * 1e3, "cells": int(np.prod(grid.shape)), "speed": V,
            "thrust_N": float(res.thrust.sum()), "lift_N": res.lift, "drag_N": res.drag,
            "pitch_moment_Nm": res.pitch_moment,
            "part_lift_N": {n: float(lift_drag(f, 0.0)[0])
                            for n, f in zip(res.part_names, res.part_force_b, strict=True)},
            "mdot_kg_s": [d["mdot"] for d in flow],
            "dp0_over_q": [d["dp0"] / q if V > 0 else float("nan") for d in flow],
            "dp0_Pa": [d["dp0"] for d in flow], "reversed": [d["reversed"] for d in flow],
            "updates": res.n_updates, "converged": bool(res.converged),
            "wall_s": time.perf_counter() - t0})
        print_row(rows[-1])
    return rows


def print_row(r):
    parts = " ".join(f"{n} {x:+.2f}" for n, x in r["part_lift_N"].items())
    fans = " ".join(f"{m:.3f}/{p:+.2f}/{rv:.0%}" for m, p, rv
                    in zip(r["mdot_kg_s"], r["dp0_over_q"], r["reversed"], strict=True))
    print(f"{r['h_mm']:5.1f} {r['cells'] / 1e6:6.2f} {r['speed']:5.1f} {r['thrust_N']:6.2f} "
          f"{r['lift_N']:6.2f} {r['drag_N']:6.2f} {r['pitch_moment_Nm']:+7.3f}  {fans}  [{parts}]"
          f"  {r['updates']} upd{'' if r['converged'] else ' (window)'} {r['wall_s']:.0f} s",
          flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--geometry", choices=["ducts", "fuselage"], default="ducts")
    ap.add_argument("--h-mm", type=float, nargs="+", default=[22.0, 16.0, 12.0, 8.0])
    ap.add_argument("--speeds", type=float, nargs="+", default=[18.3])
    ap.add_argument("--rpm", type=float, default=6000.0)
    ap.add_argument("--margin", type=float, default=0.5,
                    help="box margins as a multiple of grid_around's defaults")
    ap.add_argument("--max-updates", type=int, default=400)
    ap.add_argument("--threads", type=int, default=DEFAULT_THREADS)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    if not 0.1 <= args.margin <= 2.0:
        ap.error(f"--margin {args.margin}: allowed 0.1 .. 2.0")
    veh = load_vehicle()
    if args.geometry == "ducts":
        veh = single_fan(veh)
    margins = {k: args.margin * m for k, m in FREE_MARGINS.items()}
    rows = []
    if args.json is not None and args.json.exists():
        rows = json.loads(args.json.read_text())["rows"]
    done = {r["h_mm"] for r in rows}
    print(f"{args.geometry}, {args.rpm:.0f} RPM, AoA 0, free air, margins x {args.margin}; "
          f"per fan mdot kg/s / dp0/q / reversed share, 1.5 h above the rotor")
    print(f"{'h mm':>5s} {'Mcell':>6s} {'V':>5s} {'T N':>6s} {'L N':>6s} {'D N':>6s} "
          f"{'M_y Nm':>7s}  mdot/dp0/rev  [part lift N]")
    for r in rows:
        print_row(r)
    for h_mm in args.h_mm:
        if h_mm in done:
            continue
        rows += run_grid(veh, args.geometry, h_mm * 1e-3, args.speeds, args.rpm, margins,
                         args.threads, args.max_updates)
        if args.json is not None:
            write_text_atomic(args.json, json.dumps(
                {"geometry": args.geometry, "rpm": args.rpm, "margin": args.margin,
                 "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
