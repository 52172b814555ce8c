"""Aero tables: the coupled case precomputed on a nondimensional (mu, alpha, k) grid.

    spec   grid axes (TableSpec, bundled "tiny" / "default" or a TOML file)
    build  sweep with warm starts, checkpoints, local processes or Dask (build_table)
    store  netCDF schema, scaling, integrity hash (write_table, read_table)
    interp AeroTable: numpy and casadi interpolation, dimensional loads, speed_aoa
    (carpet plots: :mod:`ductuav.viz.carpets`; the command line: :mod:`ductuav.cli.tables`)

Names resolve lazily so that ``import ductuav.tables`` does not import casadi.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "TableSpec": "spec", "load_spec": "spec", "BUILTIN_SPECS": "spec",
    "build_table": "build", "real_case_fn": "build",
    "write_table": "store", "read_table": "store", "CHANNELS": "store", "SCHEMA": "store",
    "AeroTable": "interp", "OutOfTableWarning": "interp", "speed_aoa": "interp",
}

__all__ = sorted(_EXPORTS) + ["load_table"]


def load_table(path):
    """Load and verify an aero table file (schema, data hash) -> :class:`AeroTable`."""
    from .store import read_table
    return read_table(path)


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
