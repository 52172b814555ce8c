"""``ductuav export openfoam|jsbsim``, ``ductuav jsbsim trim|run`` and the OpenFOAM backend
of ``ductuav solve``.

RPM, degrees and m/s at this edge (named in the options); SI from here on.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from dataclasses import replace

from ..io import dumps_json
from .args import (
    add_body_lateral_option,
    add_operating_point_options,
    add_table_mismatch_option,
    finite_float,
    int_in,
)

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
    from ..export.openfoam import CaseOptions
    rpm_aft = args.rpm if args.rpm_aft is None else args.rpm_aft
    opt = CaseOptions(omega_front=args.rpm * math.pi / 30.0, omega_aft=rpm_aft * math.pi / 30.0,
                      speed=args.speed, aoa=math.radians(args.aoa), tunnel=args.tunnel,
                      iterations=args.iterations,
                      write_every=min(getattr(args, "write_every", 25), args.iterations))
    if preset is not None:
        base, boxes, body, duct, rotor, stl = GRID_PRESETS[preset]
        opt = replace(opt, base_cell=base, box_levels=boxes, body_level=body, duct_level=duct,
                      rotor_level=rotor, stl_cell=stl)
    return opt


def cmd_export_openfoam(args) -> int:
    from ..export.openfoam import write_case
    from ..vehicle import load_vehicle
    opt = replace(options_from_args(args), base_cell=args.base_cell, box_levels=args.box_levels,
                  body_level=args.body_level, duct_level=args.duct_level,
                  rotor_level=args.rotor_level, stl_cell=args.stl_cell,
                  write_every=min(args.write_every, args.iterations),
                  geometry=args.geometry, rotors=not args.fans_off,
                  transient=args.delta_t is not None, delta_t=args.delta_t or 0.0)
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
    from ..export.openfoam import write_case
    from ..export.openfoam_results import openfoam_available, read_results, run_case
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


def add_export_parser(subparsers) -> None:
    """Register ``export openfoam`` on the main CLI's sub-parsers."""
    ep = subparsers.add_parser("export", help="cases for other solvers (OpenFOAM, JSBSim)")
    sub = ep.add_subparsers(dest="export_command", required=True)
    sp = sub.add_parser("openfoam", help="a runnable OpenFOAM v1912 case of the vehicle",
                        description="Write a runnable OpenFOAM v1912 case of the vehicle (RPM, "
                                    "degrees and m/s in the options)")
    add_operating_point_options(sp)
    sp.add_argument("--out", required=True, help="case folder (created; see --force)")
    sp.add_argument("--force", action="store_true", help="replace a non-empty --out")
    sp.add_argument("--vehicle", help="vehicle TOML (default: bundled D1A)")
    sp.add_argument("--base-cell", type=finite_float(1e-3, 1.0), default=0.048,
                    help="background cell [m], adjusted so that the rotor disks lie on cell "
                         "faces (default %(default)s)")
    sp.add_argument("--box-levels", type=levels_pair, default=(1, 2),
                    help="outer,inner refinement box levels (default 1,2)")
    sp.add_argument("--body-level", type=int_in(0, 8), default=3,
                    help="refinement level on the body surface (default %(default)s)")
    sp.add_argument("--duct-level", type=int_in(0, 8), default=4,
                    help="bores, lips and exit edges (default %(default)s)")
    sp.add_argument("--rotor-level", type=int_in(0, 8), default=4,
                    help="refinement level in the rotor disks (default %(default)s)")
    sp.add_argument("--stl-cell", type=finite_float(2e-4, 0.05), default=0.003,
                    help="marching-tetrahedra lattice of the STL [m]")
    sp.add_argument("--geometry", choices=("fuselage", "ducts"), default="fuselage",
                    help="the vehicle, or its duct rings alone (default %(default)s)")
    sp.add_argument("--fans-off", action="store_true",
                    help="no rotor source: the bare walls in the stream")
    sp.add_argument("--iterations", type=int_in(1, 100000), default=300,
                    help="simpleFoam iterations, or pimpleFoam time steps with --delta-t "
                         "(default %(default)s)")
    sp.add_argument("--delta-t", type=finite_float(1e-7, 0.1),
                    help="transient: pimpleFoam (URANS) with this fixed time step [s], for "
                         "wakes that shed (default: steady simpleFoam)")
    sp.add_argument("--write-every", type=int_in(1, 100000), default=25,
                    help="iterations between written fields (default %(default)s)")
    sp.add_argument("--json", action="store_true", help="print a JSON summary")
    sp.set_defaults(func=cmd_export_openfoam)
    add_jsbsim_parsers(subparsers, sub)


# --- JSBSim (issue 20): ``export jsbsim`` and ``jsbsim trim|run`` --------------------------------
def cmd_export_jsbsim(args) -> int:

    from ..dynamics.vehicle_model import load_flight_model
    from ..export.jsbsim import ExportOptions, write_aircraft
    from ..io import check_export_dir
    opt = ExportOptions(name=args.name)
    check_export_dir(args.out, args.force)                     # before the work
    model = load_flight_model(args.table, args.vehicle,
                              accept_table_mismatch=args.accept_table_mismatch,
                              body_lateral=args.body_lateral)
    rec = write_aircraft(model, args.out, opt, force=args.force)
    out = {"aircraft": f"{args.out}/aircraft/{rec['name']}/{rec['name']}.xml",
           "spline_error_rel": rec["spline_error_rel"]}
    print(dumps_json(out) if args.json else f"wrote {out['aircraft']} (+ README.md beside it)")
    return 0


def _aircraft_dir(args, model, stack):
    """--aircraft, or a fresh export into a temporary folder (removed afterwards)."""
    if args.aircraft:
        return args.aircraft
    from ..export.jsbsim import ExportOptions, write_aircraft
    tmp = stack.enter_context(tempfile.TemporaryDirectory(prefix="ductuav_jsbsim_"))
    write_aircraft(model, f"{tmp}/ac", ExportOptions())
    return f"{tmp}/ac"


def cmd_jsbsim_run(args) -> int:
    import contextlib

    from ..dynamics.scenario import load_scenario
    from ..dynamics.vehicle_model import load_flight_model
    from ..export.jsbsim_fly import compare, fly_scenario
    from ..io import check_out_dir, result_folder, write_csv
    out = check_out_dir(args.out).absolute()                   # before the work
    sc = load_scenario(args.scenario)
    model = load_flight_model(args.table or sc.table, args.vehicle,
                              accept_table_mismatch=args.accept_table_mismatch,
                              body_lateral=args.body_lateral)
    with contextlib.ExitStack() as stack:
        run, tr = fly_scenario(sc, _aircraft_dir(args, model, stack), model)
    summary = {"scenario": str(args.scenario), "steps": int(run.t.size - 1), "dt_s": sc.dt,
               "jsbsim_wall_s": run.wall_s,
               "real_time_factor": float(run.t[-1] / run.wall_s), "trim": tr.to_dict()}
    if args.compare:
        from ..dynamics.simulate import simulate
        sim = simulate(model, tr.state, tr.control, sc.duration, sc.dt, signals=sc.signals)
        summary["error_over_peak"] = compare(run, sim)
    with result_folder(out) as folder:
        write_csv(folder / "results_jsbsim.csv", run.columns())
        folder.meta.update(summary)
    if args.json:
        print(dumps_json(summary))
        return 0
    print(f"wrote {out / 'results_jsbsim.csv'}; JSBSim ran {run.t[-1]:g} s in "
          f"{run.wall_s:.2f} s ({summary['real_time_factor']:.1f}x real time)")
    if args.compare:
        err = summary["error_over_peak"]
        print("max |JSBSim - ductuav| / peak response: " + ", ".join(
            f"{k} {100 * err[k]:.2f} %" for k in ("p", "q", "r", "phi", "theta", "psi")))
    return 0


def cmd_jsbsim_trim(args) -> int:
    import contextlib

    from ..dynamics.vehicle_model import load_flight_model
    from ..export.jsbsim_fly import check_trim
    model = load_flight_model(args.table, args.vehicle,
                              accept_table_mismatch=args.accept_table_mismatch,
                              body_lateral=args.body_lateral)
    with contextlib.ExitStack() as stack:
        c = check_trim(model, _aircraft_dir(args, model, stack), args.speed,
                       climb=math.radians(args.climb_deg))
    print(dumps_json(c.to_dict()) if args.json else
          f"trim V {args.speed:g} m/s: JSBSim accelerations at ductuav's trim state: "
          f"linear max {c.linear_max:.2e} m/s^2, angular max {c.angular_max:.2e} rad/s^2")
    return 0


def add_jsbsim_parsers(subparsers, export_sub) -> None:
    """``export jsbsim`` (on the export sub-parsers) and the top-level ``jsbsim trim|run``."""
    sp = export_sub.add_parser("jsbsim", help="the flight model as a JSBSim aircraft")
    sp.add_argument("--table", help="aero table (default: the shipped one)")
    sp.add_argument("--vehicle", help="vehicle TOML (default: bundled D1A)")
    add_table_mismatch_option(sp)
    add_body_lateral_option(sp)
    sp.add_argument("--name", default="d1a", help="aircraft name (default %(default)s)")
    sp.add_argument("--out", required=True, help="output folder (created; see --force)")
    sp.add_argument("--force", action="store_true", help="replace a non-empty --out")
    sp.add_argument("--json", action="store_true", help="print a JSON summary")
    sp.set_defaults(func=cmd_export_jsbsim)
    jp = subparsers.add_parser("jsbsim", help="fly the exported aircraft in JSBSim "
                               "(pip install 'ductuav[jsbsim]')")
    jsub = jp.add_subparsers(dest="jsbsim_command", required=True)
    for name, hlp in (("trim", "JSBSim's accelerations at a ductuav trim state"),
                      ("run", "fly a scenario file's inputs from its trim in JSBSim")):
        p = jsub.add_parser(name, help=hlp)
        if name == "run":
            p.add_argument("scenario", help="scenario TOML (simulation, no SAS/turbulence)")
            p.add_argument("--out", required=True,
                           help="result folder (results_jsbsim.csv, run.json); new, empty or "
                                "an earlier result")
            p.add_argument("--compare", action="store_true",
                           help="also run ductuav simulate; errors / peak in run.json")
        else:
            p.add_argument("--speed", type=finite_float(0.0, 40.0), default=0.0,
                           help="airspeed [m/s]")
            p.add_argument("--climb-deg", type=finite_float(-30.0, 30.0), default=0.0,
                           help="flight-path angle [deg] (default %(default)s)")
        p.add_argument("--aircraft", help="exported folder (default: export to a temporary one)")
        p.add_argument("--table", help="aero table (default: the shipped one)")
        p.add_argument("--vehicle", help="vehicle TOML (default: bundled D1A)")
        add_table_mismatch_option(p)
        add_body_lateral_option(p)
        p.add_argument("--json", action="store_true", help="print JSON")
        p.set_defaults(func=cmd_jsbsim_run if name == "run" else cmd_jsbsim_trim)
