"""``ductuav export openfoam`` and the OpenFOAM backend of ``ductuav solve``.

RPM, degrees and m/s at this edge (named in the options); SI from here on.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from dataclasses import replace

from ..cli.args import finite_float, int_in
from ..io import dumps_json

#: mesh presets of ``solve --backend openfoam --grid``: (base cell [m], box levels, body,
#: duct, rotor level, STL lattice [m]); "coarse" is the export's default
GRID_PRESETS = {
    "test": (0.096, (1, 2), 2, 3, 3, 0.006),
    "coarse": (0.048, (1, 2), 3, 4, 4, 0.003),
    "medium": (0.048, (1, 2), 3, 5, 4, 0.002),
    "fine": (0.048, (2, 3), 4, 5, 5, 0.0015),
}


def levels_pair(text: str) -> tuple[int, int]:
    """argparse type: 'A,B' -> (A, B), two refinement levels 0..8."""
    try:
        a, b = (int(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two levels A,B, got {text!r}") from None
    if not (0 <= a <= 8 and 0 <= b <= 8):
        raise argparse.ArgumentTypeError(f"levels {text!r} must be in 0..8")
    return a, b


def options_from_args(args, preset: str | None = None):
    from .openfoam import CaseOptions
    rpm_aft = args.rpm if args.rpm_aft is None else args.rpm_aft
    opt = CaseOptions(omega_front=args.rpm * math.pi / 30.0, omega_aft=rpm_aft * math.pi / 30.0,
                      speed=args.speed, aoa=math.radians(args.aoa), tunnel=args.tunnel,
                      iterations=args.iterations)
    if preset is not None:
        base, boxes, body, duct, rotor, stl = GRID_PRESETS[preset]
        opt = replace(opt, base_cell=base, box_levels=boxes, body_level=body, duct_level=duct,
                      rotor_level=rotor, stl_cell=stl)
    return opt


def cmd_export_openfoam(args) -> int:
    from ..vehicle import load_vehicle
    from .openfoam import write_case
    opt = replace(options_from_args(args), base_cell=args.base_cell, box_levels=args.box_levels,
                  body_level=args.body_level, duct_level=args.duct_level,
                  rotor_level=args.rotor_level, stl_cell=args.stl_cell,
                  write_every=min(args.write_every, args.iterations),
                  geometry=args.geometry, rotors=not args.fans_off)
    rec = write_case(load_vehicle(args.vehicle), opt, args.out, force=args.force)
    summary = {"case": str(args.out), "layout": rec["layout"],
               "stl_triangles": rec["stl_triangles"], "run": f"{args.out}/Allrun"}
    print(dumps_json(summary) if args.json else
          f"wrote {args.out} (background cell {rec['layout']['h0']:.4g} m, rotor cell "
          f"{rec['layout']['h_rotor']:.4g} m); run it with {args.out}/Allrun")
    return 0


def solve_openfoam(args, vehicle) -> dict:
    """``solve --backend openfoam``: write the case (``--case`` or a new temporary folder),
    run it, read it back."""
    from .openfoam import write_case
    from .openfoam_results import openfoam_available, read_results, run_case
    if not openfoam_available():
        from ..errors import ConfigError
        raise ConfigError("--backend openfoam: OpenFOAM is not installed (Debian: apt-get "
                           "install openfoam, v1912); use the default backend")
    opt = replace(options_from_args(args, args.grid),
                  write_every=min(25, args.iterations))
    case = args.case or tempfile.mkdtemp(prefix="ductuav_openfoam_")
    write_case(vehicle, opt, case, force=args.force)
    print(f"OpenFOAM case in {case}", file=sys.stderr)
    total = run_case(case, nice=args.nice)
    out = read_results(case)
    out["case"] = str(case)
    out["total_wall_s"] = total
    if not args.history:
        out.pop("history")
    return out


def add_case_args(sp, with_solve_defaults: bool = False) -> None:
    """Operating-point options shared by ``export openfoam`` and ``solve``."""
    sp.add_argument("--rpm", type=finite_float(100.0, 15000.0), default=6000.0)
    sp.add_argument("--rpm-aft", type=finite_float(100.0, 15000.0))
    sp.add_argument("--speed", type=finite_float(0.0, 60.0), default=0.0, help="airspeed [m/s]")
    sp.add_argument("--aoa", type=finite_float(-90.0, 90.0), default=0.0, help="AoA [deg]")
    sp.add_argument("--tunnel", action="store_true",
                    help="Hammond test section 0.609 x 0.914 m (slip walls) instead of free "
                         "air; speed > 0, AoA 0")


def add_export_parser(subparsers) -> None:
    """Register ``export openfoam`` on the main CLI's sub-parsers."""
    ep = subparsers.add_parser("export", help="cases for other solvers (OpenFOAM)")
    sub = ep.add_subparsers(dest="export_command", required=True)
    sp = sub.add_parser("openfoam", help="a runnable OpenFOAM v1912 case of the vehicle",
                        description=__doc__)
    add_case_args(sp)
    sp.add_argument("--out", required=True, help="case folder (created; see --force)")
    sp.add_argument("--force", action="store_true", help="replace a non-empty --out")
    sp.add_argument("--vehicle", help="vehicle TOML (default: bundled D1A)")
    sp.add_argument("--base-cell", type=finite_float(1e-3, 1.0), default=0.048,
                    help="background cell [m], adjusted so that the rotor disks lie on cell "
                         "faces (default %(default)s)")
    sp.add_argument("--box-levels", type=levels_pair, default=(1, 2),
                    help="outer,inner refinement box levels (default 1,2)")
    sp.add_argument("--body-level", type=int_in(0, 8), default=3)
    sp.add_argument("--duct-level", type=int_in(0, 8), default=4,
                    help="bores, lips and exit edges (default %(default)s)")
    sp.add_argument("--rotor-level", type=int_in(0, 8), default=4)
    sp.add_argument("--stl-cell", type=finite_float(2e-4, 0.05), default=0.003,
                    help="marching-tetrahedra lattice of the STL [m]")
    sp.add_argument("--geometry", choices=("fuselage", "ducts"), default="fuselage",
                    help="the vehicle, or its duct rings alone (default %(default)s)")
    sp.add_argument("--fans-off", action="store_true",
                    help="no rotor source: the bare walls in the stream")
    sp.add_argument("--iterations", type=int_in(1, 100000), default=300)
    sp.add_argument("--write-every", type=int_in(1, 100000), default=25)
    sp.add_argument("--json", action="store_true")
    sp.set_defaults(func=cmd_export_openfoam)
