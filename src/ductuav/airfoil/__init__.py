"""Airfoil polars: CSV format, Viterna extension to +/-180 deg, smooth interpolation."""

from .polar import Polar, ReynoldsPolar, bundled_polar_names, load_polar
from .viterna import viterna_cd_max

__all__ = ["Polar", "ReynoldsPolar", "bundled_polar_names", "load_polar", "viterna_cd_max"]
