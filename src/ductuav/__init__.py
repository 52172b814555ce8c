"""ductuav: flight dynamics of a tandem dual-ducted-fan UAV (PSU D1A class).

Pipeline: airfoil polars -> rotor BET/BEMT -> coupled BET/momentum-source flow model
-> aero tables -> 6-DOF trim, simulation and optimal control.

Body axes everywhere: x forward, y right, z down. SI units inside the package.
"""

__version__ = "0.1.0"
