"""Viewers: the FlightRecord data contract, rerun logging and matplotlib report figures.

Imports flow one way: ``record`` (numpy only) <- ``rerun_log`` (rerun) and ``report``
(matplotlib, Agg). Nothing in the physics packages imports this one.
"""

from .record import FlightRecord, load_results_csv, record_from_columns

__all__ = ["FlightRecord", "load_results_csv", "record_from_columns"]
