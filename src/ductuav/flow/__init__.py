"""Incompressible flow solver with momentum-source rotors (MAC grid, FFT projection, numba).

Modules: :mod:`grid` (MAC grid, freestream), :mod:`geometry` (SDFs, volume fractions, parts),
:mod:`kernels` (compiled stencils), :mod:`poisson` (FFT pressure solve), :mod:`boundary`
(open-box conditions), :mod:`solver` (the stepping lifecycle).
"""

from .geometry import Geometry
from .grid import NG, Grid, freestream_b, grid_around
from .poisson import PoissonFFT
from .solver import FlowSolver, PartLoad, StepStats

__all__ = ["NG", "FlowSolver", "Geometry", "Grid", "PartLoad", "PoissonFFT", "StepStats",
           "freestream_b", "grid_around"]
