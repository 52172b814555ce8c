"""The flow solver's canonical ladder, rungs 1-3 (the flow-walls issue): bare rings in axial
flow and at incidence, a flat plate at 5 deg, against independent predictions.

    python scripts/canonical_walls.py [--h-mm 30 22] [--cases all] [--wall log-law]
        [--json out.json]

Cases (10 m/s, free air, no fan; --cases picks some by name):
  ring-axial, ring-8.7   the vehicle's duct ring (24 mm wall, 12 mm lips), axial / 8.7 deg
  ring-sharp-axial, ring-sharp-8.7   the same ring with the vehicle's sharp exit edge
  thin-axial, thin-4.4, thin-8.7   the same ring 4 mm thin (mid-wall D = 0.267 m, c = 0.10 m)
  plate-5                2-D plate, c = 0.10 m, 2 mm, grid-aligned, the stream at 5 deg
Per case: two flow-through times, then the mean over 0.5 more. Ring: mass flow through the
bore at mid-chord over rho V_axial pi R_i^2, C_D and C_L on D c (wind axes). References:
ring C_L = the vortex lattice of ductuav.canonical.ring_wing (thin ring, converged lattice);
plate C_L = the discrete-vortex plate between free-jet boundaries at the box's height
(ductuav.canonical.plate_2d); the thick (24 mm) ring: the OpenFOAM RANS of the same shape
(docs/openfoam_reference/ring24*.json) where it has run. Criteria (the issue's): ring axial
mdot >= 0.97 and C_D <= 0.55 (the blunt-base band of docs/flow_walls.md item 6; the issue's
first bound, 0.25, lay under the references' own 0.28-0.30); ring C_L within 20 % of the
lattice; plate within 10 %; thick ring against its RANS: C_D within 30 %, C_L within 20 % or
0.05. Each row says PASS or FAIL; the exit code is 1 when any row fails. ``--json`` is
written atomically after each case; a rerun with the same file skips the cases it holds.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from ductuav.canonical import ring_wing, solve_plate_in_channel
from ductuav.canonical.flow_cases import plate_case, ring_case
from ductuav.flow.solver import DEFAULT_THREADS
from ductuav.flow.walls import WALL_MODELS
from ductuav.io import write_text_atomic

D, C = 0.267, 0.10
CASES = {"ring-axial": (0.024, 0.0), "ring-8.7": (0.024, 8.7), "ring-sharp-axial": (0.024, 0.0),
         "ring-sharp-8.7": (0.024, 8.7),
         "thin-axial": (0.004, 0.0), "thin-4.4": (0.004, 4.4), "thin-8.7": (0.004, 8.7),
         "plate-5": (0.002, 5.0)}


#: the RANS of the thick rings (scripts/openfoam_reference.py), where it has run
RANS_DIR = Path(__file__).resolve().parents[1] / "docs" / "openfoam_reference"


def verdicts(name, r, refs):
    """[(criterion text, pass)] of one case: the issue's criteria, and for the thick ring the
    RANS of the same shape (C_D within 30 %; C_L within 20 % or 0.05)."""
    rans = refs.get("rans", {}).get(name)
    if name.endswith("axial"):
        out = [(f"mdot/(rho V A) {r['mdot_ratio']:.3f} >= 0.97 (open area: "
                f"{r['mdot_open_ratio']:.3f})", r["mdot_ratio"] >= 0.97),
               (f"C_D {r['CD']:.3f} <= 0.55", r["CD"] <= 0.55)]
        if rans:
            out.append((f"C_D {r['CD']:.3f} vs RANS {rans['CD']:.3f} (within 30 %)",
                        abs(r["CD"] / rans["CD"] - 1.0) <= 0.30))
        return out
    if rans:
        tol = max(0.2 * abs(rans["CL"]), 0.05)
        return [(f"C_L {r['CL']:.3f} vs RANS {rans['CL']:.3f} (within {tol:.3f})",
                 abs(r["CL"] - rans["CL"]) <= tol)]
    ref = refs[name]
    tol = 0.10 if name == "plate-5" else 0.20
    err = r["CL"] / ref - 1.0
    return [(f"C_L {r['CL']:.3f} vs {ref:.3f} ({100 * err:+.1f} %, within {100 * tol:.0f} %)",
             abs(err) <= tol)]


def references(h_list):
    """Thin rings: the vortex lattice; the plate: the channel plate; the thick ring: the RANS
    of the same shape where its JSON is in docs/openfoam_reference/ (the thin-ring lattice is
    not that section's lift), else the lattice."""
    refs = {f"thin-{a}": ring_wing.solve_ring_wing(math.radians(float(a)), D, C).CL
            for a in ("4.4", "8.7")}
    refs["ring-8.7"] = refs["ring-sharp-8.7"] = refs["thin-8.7"]
    H = 0.5 * round(0.6 / h_list[0]) * h_list[0]
    refs["plate-5"] = solve_plate_in_channel(math.radians(5.0), C, H, "free_jet").CL
    rings = [json.loads(f.read_text())["ring"] for f in sorted(RANS_DIR.glob("ring*.json"))]
    refs["rans"] = {g["canonical_case"]: g for g in rings if g["thickness_m"] > 0.01}
    return refs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h-mm", type=float, nargs="+", default=[30.0, 22.0])
    ap.add_argument("--cases", nargs="+", default=["all"], choices=["all", *CASES])
    ap.add_argument("--wall", choices=WALL_MODELS, default="log-law")
    ap.add_argument("--threads", type=int, default=DEFAULT_THREADS)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--wall-ghosts", action=argparse.BooleanOptionalAction, default=True,
                    help="slip-wall ghosts in the advection stencils (FlowSolver(wall_ghosts=), "
                         "default on; --no-wall-ghosts for the plain staircase)")
    args = ap.parse_args(argv)
    names = list(CASES) if "all" in args.cases else args.cases
    hs = [h / 1000.0 for h in args.h_mm]
    done = json.loads(args.json.read_text()) if args.json and args.json.exists() else {}
    refs = references(hs)
    failed = False
    for name in names:
        t, inc = CASES[name]
        for h in hs:
            key = f"{name}@{h * 1e3:.0f}mm/{args.wall}" + ("/ghosts" if args.wall_ghosts else "")
            if key not in done:
                t0 = time.perf_counter()
                r = (plate_case(inc, h, args.wall, args.threads, wall_ghosts=args.wall_ghosts)
                     if name == "plate-5" else
                     ring_case(t, inc, h, args.wall, args.threads,
                               exit_radius=0.0 if "sharp" in name else None,
                               wall_ghosts=args.wall_ghosts))
                r["wall_s"] = time.perf_counter() - t0
                done[key] = r
                if args.json:
                    write_text_atomic(args.json, json.dumps(done, indent=1))
            r = done[key]
            for text, ok in verdicts(name, r, refs):
                failed |= not ok
                print(f"{key:28s} {text:52s} {'PASS' if ok else 'FAIL'}  "
                      f"({r['cells']} cells, {r['wall_s']:.0f} s)", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
