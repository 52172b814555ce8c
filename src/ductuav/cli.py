"""Command line: ``ductuav rotor|propeller|polar|solve|export|tables|trim|simulate|optimize|
report|demo``.

Thin I/O at the edge.

Units at this edge: RPM, degrees and m/s, named in the options.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from .cliutil import finite_float, float_range, int_in, run_command
from .io import dumps_json


def _rotor_of(args):
    from .vehicle import load_rotor_file, load_vehicle
    if args.rotor:
        return load_rotor_file(args.rotor)
    return load_vehicle(args.vehicle).rotor


def cmd_rotor(args) -> int:
    from .rotor.propeller import propeller_point
    rotor = _rotor_of(args)
    pt = propeller_point(rotor, args.rpm, args.speed, blades=args.blades,
                         tip_loss=args.tip_loss, tip_gap=args.tip_gap, swirl=not args.no_swirl)
    if args.json:
        print(dumps_json(pt.to_json()))
    else:
        for k, v in pt.to_json().items():
            print(f"{k:>14s}  {v}")
    return 0


def cmd_propeller(args) -> int:
    from .rotor.propeller import propeller_sweep
    rotor = _rotor_of(args)
    pts = propeller_sweep(rotor, args.rpm, args.j, blades=args.blades, tip_loss=args.tip_loss,
                          tip_gap=args.tip_gap)
    if args.json:
        print(dumps_json([p.to_json() for p in pts]))
        return 0
    print(f"{'J':>6s} {'CT':>8s} {'CP':>8s} {'eta':>6s} {'thrust_N':>9s} {'power_W':>8s}")
    for p in pts:
        print(f"{p.J:6.3f} {p.CT:8.4f} {p.CP:8.4f} {p.eta:6.3f} {p.thrust:9.3f} {p.power:8.2f}")
    return 0


def cmd_polar(args) -> int:
    from .airfoil.neuralfoil_gen import polar_cli
    polar_cli(args.airfoil, args.out, args.reynolds, args.n_crit, args.model_size)
    return 0


def cmd_solve(args) -> int:
    import dataclasses

    from .coupling.case import CaseSettings, case_grid, solve_case
    from .coupling.duct_flow import duct_flow
    from .vehicle import load_vehicle
    v = load_vehicle(args.vehicle)
    if args.polar:
        from .airfoil import load_polar
        polar = load_polar(args.polar, aspect_ratio=v.rotor.aspect_ratio)
        v = dataclasses.replace(v, rotor=dataclasses.replace(v.rotor, polar=polar))
    if args.backend == "openfoam":
        from .export.cli import solve_openfoam
        print(dumps_json(solve_openfoam(args, v)))
        return 0
    settings = CaseSettings.for_grid(args.grid, rotor_model=args.rotor_model,
                                     max_updates=args.max_updates,
                                     domain="tunnel" if args.tunnel else "free",
                                     wall=args.wall)
    rpm_aft = args.rpm if args.rpm_aft is None else args.rpm_aft

    def progress(k, res):
        print(f"\rupdate {k:4d}  RMSD front/aft "
              + " ".join(f"{x:8.2e}" for x in res), end="", file=sys.stderr, flush=True)

    res, state = solve_case(v, args.rpm, rpm_aft, args.speed, np.radians(args.aoa), settings,
                            progress=progress, threads=args.threads)
    print(file=sys.stderr)
    out = res.summary()
    for f, d in zip(v.fans, duct_flow(case_grid(v, settings), state, v, args.speed),
                    strict=True):
        out[f"mdot_{f.name}_kg_s"] = d["mdot"]
        out[f"inlet_dp0_{f.name}_Pa"] = d["dp0"]
    if args.json:
        print(dumps_json(out))
    else:
        for k, val in out.items():
            print(f"{k:>22s}  {val:.4g}" if isinstance(val, float) else f"{k:>22s}  {val}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ductuav", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    def rotor_opts(sp):
        sp.add_argument("--rpm", type=finite_float(1.0, 1e5), default=6000.0)
        sp.add_argument("--vehicle", help="vehicle TOML (default: bundled D1A)")
        sp.add_argument("--rotor", help="TOML file with a [rotor] table (vehicle schema)")
        sp.add_argument("--blades", type=int, choices=range(1, 13), metavar="N")
        sp.add_argument("--tip-loss", action=argparse.BooleanOptionalAction, default=True)
        sp.add_argument("--tip-gap", type=finite_float(0.0, 1.0),
                        help="tip clearance / R: blends the tip loss for a ducted rotor")
        sp.add_argument("--json", action="store_true")

    sp = sub.add_parser("rotor", help="isolated rotor by BEMT (hover or axial climb)")
    rotor_opts(sp)
    sp.add_argument("--speed", type=finite_float(0.0, 200.0), default=0.0, help="axial speed [m/s]")
    sp.add_argument("--no-swirl", action="store_true")
    sp.set_defaults(func=cmd_rotor)

    sp = sub.add_parser("propeller", help="CT, CP, eta vs advance ratio J")
    rotor_opts(sp)
    sp.add_argument("--j", type=float_range, default=float_range("0:1.0:0.1"),
                    help="START:STOP:STEP")
    sp.set_defaults(func=cmd_propeller)

    sp = sub.add_parser("polar", help="generate a polar CSV with NeuralFoil (extra 'polars')")
    sp.add_argument("--airfoil", required=True, help="e.g. goe527, naca4412")
    sp.add_argument("--out", required=True)
    sp.add_argument("--reynolds", type=finite_float(1e3, 1e8), default=7e4)
    sp.add_argument("--n-crit", type=finite_float(1.0, 15.0), default=9.0)
    sp.add_argument("--model-size", default="xxlarge")
    sp.set_defaults(func=cmd_polar)

    sp = sub.add_parser("solve", help="one coupled BET / momentum-source case")
    sp.add_argument("--rpm", type=finite_float(100.0, 15000.0), default=6000.0)
    sp.add_argument("--rpm-aft", type=finite_float(100.0, 15000.0))
    sp.add_argument("--speed", type=finite_float(0.0, 60.0), default=0.0, help="airspeed [m/s]")
    sp.add_argument("--aoa", type=finite_float(-90.0, 90.0), default=0.0, help="AoA [deg]")
    sp.add_argument("--polar", help="polar name or CSV path (default: the vehicle's)")
    sp.add_argument("--grid", choices=("test", "coarse", "medium", "fine"), default="coarse")
    sp.add_argument("--rotor-model", choices=("bet", "uniform"), default="bet")
    sp.add_argument("--max-updates", type=int, default=200)
    sp.add_argument("--tunnel", action="store_true",
                    help="slip walls of the Hammond test section (60.9 x 91.4 cm) instead of "
                         "free air; speed > 0, AoA 0")
    from .flow.walls import WALL_MODELS
    sp.add_argument("--wall", choices=WALL_MODELS, default=WALL_MODELS[0],
                    help="wall shear on the vehicle's surfaces (default %(default)s: Spalding's "
                         "law of the wall)")
    from .flow.solver import DEFAULT_THREADS
    ncpu = os.cpu_count() or 1
    sp.add_argument("--threads", type=int_in(1, ncpu), default=DEFAULT_THREADS,
                    help=f"flow-solver threads, 1-{ncpu} (default %(default)s); the result "
                         "does not depend on it")
    sp.add_argument("--vehicle")
    sp.add_argument("--json", action="store_true")
    sp.add_argument("--backend", choices=("ductuav", "openfoam"), default="ductuav",
                    help="openfoam: write the case (export openfoam, --grid as a mesh preset), "
                         "run it with OpenFOAM v1912 and print the same JSON keys")
    sp.add_argument("--case", help="openfoam: case folder (default: a new temporary one)")
    sp.add_argument("--force", action="store_true", help="openfoam: replace a non-empty --case")
    sp.add_argument("--iterations", type=int_in(1, 100000), default=300,
                    help="openfoam: simpleFoam iterations (default %(default)s)")
    sp.add_argument("--nice", type=int_in(0, 19), default=0, help="openfoam: run niced")
    sp.add_argument("--history", action="store_true",
                    help="openfoam: include the per-iteration force and residual history")
    sp.set_defaults(func=cmd_solve)

    from .export.cli import add_export_parser
    add_export_parser(sub)

    from .dynamics.cli import add_simulate_parser, add_trim_parser
    from .tables.cli import add_tables_parser
    add_tables_parser(sub)
    add_trim_parser(sub)
    add_simulate_parser(sub)
    from .ocp.cli import add_optimize_parser
    add_optimize_parser(sub)
    from .report import add_report_parser
    add_report_parser(sub)

    from .demo import add_demo_parser
    add_demo_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    return run_command(build_parser().parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
