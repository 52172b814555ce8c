"""Optimal transitions (hover <-> cruise) of the 6-DOF model by direct multiple shooting.

    config      TransitionProblem (frozen, validated) and load_problem (TOML)
    transition  TransitionOCP (casadi Opti + IPOPT), solve_transition, TransitionResult,
                the full-model re-simulation check (files: ductuav.results)

Names resolve lazily (``import ductuav.ocp`` does not import casadi).
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "TransitionProblem": "config", "load_problem": "config",
    "TransitionOCP": "transition", "TransitionResult": "transition",
    "LongitudinalDynamics": "transition", "solve_transition": "transition",
    "check_transition": "transition",
    "lift_state": "transition", "restrict_state": "transition", "LON_STATES": "transition",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
