"""``ductuav tables build|info|check|plot``: thin I/O at the edge (RPM, metres, degrees).

Registered by the main CLI with ``add_tables_parser(sub)``. Heavy imports stay inside commands.
"""

from __future__ import annotations

import argparse
import json

from ..io import check_out_dir, check_out_file, result_folder
from .args import EXIT_FAILED, finite_float, int_in


def cmd_build(args, *, case_fn=None, settings=None) -> int:
    """Build a table. ``case_fn``/``settings`` override the coupled solver (tests)."""
    from ..tables.build import build_table, default_settings
    from ..tables.spec import load_spec
    from ..vehicle import load_vehicle

    check_out_file(args.out)
    vehicle = load_vehicle(args.vehicle)
    spec = load_spec(args.spec)
    if args.reference_rpm is not None:
        spec = spec.with_reference_rpm(args.reference_rpm)
    if case_fn is None:
        settings = default_settings(args.h) if settings is None else settings
    elif settings is None and args.h is not None:
        settings = {"h": args.h}
    out = build_table(vehicle, spec, args.out, case_fn=case_fn, workers=args.workers,
                      scheduler=args.scheduler, progress=not args.quiet, settings=settings)
    print(f"wrote {out} ({spec.n_cases} cases, spec {spec.name!r}, "
          f"{spec.reference_rpm:g} RPM reference)")
    return 0


def table_info(table) -> dict:
    """Summary of a loaded table (JSON-able)."""
    import numpy as np
    a = table.attrs
    conv = table.converged
    return {
        "file": table.source, "schema": a.get("schema"), "vehicle": a.get("vehicle_name"),
        "vehicle_sha256": a.get("vehicle_sha256"), "polar": a.get("polar_name"),
        "spec": json.loads(a.get("spec", "{}")),
        "case_settings": json.loads(a.get("case_settings", "{}")),
        "case_fn": a.get("case_fn"), "package_version": a.get("package_version"),
        "git_commit": a.get("git_commit"), "date_utc": a.get("date_utc"),
        "reference_rpm": table.reference_rpm, "rho": table.rho,
        "rotor_radius": table.radius, "mu": table.mu.tolist(),
        "alpha_deg": np.degrees(table.alpha).round(6).tolist(), "k": table.k.tolist(),
        "shape": list(table.shape), "n_channels": len(table.channels),
        "channels": list(table.channels),
        "disk_grid": list(next(iter(table.disk.values())).shape[3:]),
        "grid_points_converged": int(conv.sum()), "grid_points": int(conv.size),
        "data_sha256": a.get("data_sha256"),
    }


def cmd_info(args) -> int:
    from ..tables.store import read_table
    info = table_info(read_table(args.path))
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    for k, v in info.items():
        if k == "channels":
            v = " ".join(v)
        print(f"{k:>22s}  {v}")
    return 0


def check_table(table) -> list[str]:
    """Problems beyond schema and hash (checked on load): channels, axes, finiteness."""
    import numpy as np

    from ..tables.store import CHANNELS
    problems = []
    if tuple(table.channels) != CHANNELS:
        problems.append("channel set differs from this ductuav's CHANNELS")
    for name, ax in (("mu", table.mu), ("alpha", table.alpha), ("k", table.k)):
        if ax.size < 2 or np.any(np.diff(ax) <= 0):
            problems.append(f"axis {name} is not strictly increasing with >= 2 values")
    bad = ~np.isfinite(table.data)
    for i in np.flatnonzero(bad.any(axis=(0, 1, 2))):
        problems.append(f"channel {table.channels[i]}: {int(bad[..., i].sum())} non-finite")
    for n, d in table.disk.items():
        if not np.all(np.isfinite(d)):
            problems.append(f"{n}: {int((~np.isfinite(d)).sum())} non-finite")
    if not np.all(np.isfinite(table.residual)):
        problems.append("residual: non-finite values")
    return problems


def cmd_check(args) -> int:
    import numpy as np

    from ..tables.store import read_table
    table = read_table(args.path)          # schema + data hash (ConfigError on failure)
    print(f"{args.path}: schema {table.attrs.get('schema')} ok, data hash ok")
    problems = check_table(table)
    n_bad = int((table.converged == 0).sum())
    print(f"{args.path}: {int(table.converged.sum())} of {table.converged.size} grid points "
          f"converged; max residual {float(np.max(table.residual)):.3g}")
    if n_bad:
        idx = np.argwhere(table.converged == 0)[:10]
        pts = ", ".join(f"(mu {table.mu[i]:g}, alpha {np.degrees(table.alpha[j]):g} deg, "
                        f"k {table.k[l]:g})" for i, j, l in idx)
        print(f"{args.path}: not converged: {pts}{' ...' if n_bad > 10 else ''}")
        if args.strict:
            problems.append(f"{n_bad} grid points not converged (--strict)")
    for p in problems:
        print(f"{args.path}: FAIL {p}")
    if problems:
        return EXIT_FAILED
    print(f"{args.path}: all values finite; OK")
    return 0


def cmd_plot(args) -> int:
    from ..tables.store import read_table
    from ..viz.carpets import carpet_plots
    check_out_dir(args.out)
    table = read_table(args.path)
    with result_folder(args.out) as folder:
        folder.meta.update({"table": table.source, "data_sha256": table.attrs.get("data_sha256"),
                            "rpm": args.rpm, "k": args.k})
        carpet_plots(table, folder.path, rpm=args.rpm, k=args.k)
    for p in folder.files:
        print(p)
    return 0


def add_tables_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``tables build|info|check|plot`` on the main CLI's sub-parsers."""
    tp = subparsers.add_parser("tables", help="aero tables: build, info, check, plot",
                               description=__doc__)
    sub = tp.add_subparsers(dest="tables_command", required=True)

    sp = sub.add_parser("build", help="sweep the (mu, alpha, k) grid with the coupled solver")
    sp.add_argument("--vehicle", help="vehicle TOML (default: bundled D1A)")
    sp.add_argument("--spec", default="default", help="tiny | default | TOML file")
    sp.add_argument("--out", required=True, help="output netCDF file")
    sp.add_argument("--workers", type=int_in(1, 1024), default=1, help="local processes")
    sp.add_argument("--scheduler", help="Dask scheduler address (tcp://host:8786)")
    sp.add_argument("--reference-rpm", type=finite_float(100.0, 1e5),
                    help="front-fan RPM at which the grid is solved (default: the spec's)")
    sp.add_argument("--h", type=finite_float(1e-4, 1.0), help="flow grid spacing [m]")
    sp.add_argument("--quiet", action="store_true", help="no progress line")
    sp.set_defaults(func=cmd_build)

    sp = sub.add_parser("info", help="axes, channels and provenance of a table")
    sp.add_argument("path", help="aero table (netCDF)")
    sp.add_argument("--json", action="store_true", help="print JSON")
    sp.set_defaults(func=cmd_info)

    sp = sub.add_parser("check", help="schema, data hash, finiteness, convergence counts")
    sp.add_argument("path", help="aero table (netCDF)")
    sp.add_argument("--strict", action="store_true", help="non-converged points fail")
    sp.set_defaults(func=cmd_check)

    sp = sub.add_parser("plot", help="carpet PNGs: thrust, H-force, pitch moment, power")
    sp.add_argument("path", help="aero table (netCDF)")
    sp.add_argument("--out", required=True, help="output folder (PNG + run.json), replaced as "
                                                 "a whole")
    sp.add_argument("--rpm", type=finite_float(100.0, 1e5), help="front RPM (default: reference)")
    sp.add_argument("--k", type=finite_float(0.2, 5.0), default=1.0, help="RPM ratio aft/front")
    sp.set_defaults(func=cmd_plot)
    return tp
