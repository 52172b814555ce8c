"""``ductuav rotor|propeller|polar``: the isolated rotor (BEMT, BET) and airfoil polars.

RPM and m/s at this edge (named in the options); SI inside.
"""

from __future__ import annotations

import argparse

from ..io import dumps_json
from .args import finite_float, float_range


def _rotor_of(args):
    from ..vehicle import load_rotor_file, load_vehicle
    if args.rotor:
        return load_rotor_file(args.rotor)
    return load_vehicle(args.vehicle).rotor


def cmd_rotor(args) -> int:
    from ..rotor.propeller import propeller_point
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
    from ..rotor.propeller import propeller_sweep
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
    from ..airfoil.neuralfoil_gen import polar_cli
    polar_cli(args.airfoil, args.out, args.reynolds, args.n_crit, args.model_size)
    return 0


def add_rotor_parsers(sub) -> None:
    """Register ``rotor``, ``propeller`` and ``polar`` on the main CLI's sub-parsers."""
    def rotor_opts(sp):
        sp.add_argument("--rpm", type=finite_float(1.0, 1e5), default=6000.0,
                        help="rotor speed [RPM] (default %(default)s)")
        sp.add_argument("--vehicle", help="vehicle TOML (default: bundled D1A)")
        sp.add_argument("--rotor", help="TOML file with a [rotor] table (vehicle schema)")
        sp.add_argument("--blades", type=int, choices=range(1, 13), metavar="N",
                        help="blade count 1-12 (default: the rotor file's)")
        sp.add_argument("--tip-loss", action=argparse.BooleanOptionalAction, default=True,
                        help="Prandtl tip loss (default: on)")
        sp.add_argument("--tip-gap", type=finite_float(0.0, 1.0),
                        help="tip clearance / R: blends the tip loss for a ducted rotor")
        sp.add_argument("--json", action="store_true", help="print JSON")

    sp = sub.add_parser("rotor", help="isolated rotor by BEMT (hover or axial climb)")
    rotor_opts(sp)
    sp.add_argument("--speed", type=finite_float(0.0, 200.0), default=0.0, help="axial speed [m/s]")
    sp.add_argument("--no-swirl", action="store_true", help="BEMT without wake swirl")
    sp.set_defaults(func=cmd_rotor)

    sp = sub.add_parser("propeller", help="CT, CP, eta vs advance ratio J")
    rotor_opts(sp)
    sp.add_argument("--j", type=float_range, default="0:1.0:0.1",
                    help="START:STOP:STEP")
    sp.set_defaults(func=cmd_propeller)

    sp = sub.add_parser("polar", help="generate a polar CSV with NeuralFoil (extra 'polars')")
    sp.add_argument("--airfoil", required=True, help="e.g. goe527, naca4412")
    sp.add_argument("--out", required=True, help="polar CSV file to write")
    sp.add_argument("--reynolds", type=finite_float(1e3, 1e8), default=7e4,
                    help="chord Reynolds number (default %(default)g)")
    sp.add_argument("--n-crit", type=finite_float(1.0, 15.0), default=9.0,
                    help="e^N transition criterion (default %(default)s)")
    sp.add_argument("--model-size", default="xxlarge",
                    help="NeuralFoil model size (default %(default)s)")
    sp.set_defaults(func=cmd_polar)
