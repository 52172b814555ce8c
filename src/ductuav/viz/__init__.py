"""Viewers of :class:`ductuav.record.FlightRecord`: rerun logging and matplotlib report figures.

Imports flow one way: ``ductuav.record`` (numpy only) <- ``rerun_log`` (rerun) and ``report``
(matplotlib, Agg). Nothing in the physics packages imports this one. Display units (degrees,
RPM) are made here, at the plot.
"""
