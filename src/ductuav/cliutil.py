"""Shared command-line helpers: checked argparse types, JSON output, error handling."""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from .errors import DuctUAVError


def finite_float(lo: float, hi: float):
    """argparse type: a finite float in [lo, hi]; the message names the allowed range."""
    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        if not math.isfinite(x) or not lo <= x <= hi:
            raise argparse.ArgumentTypeError(f"{x:g} is outside the allowed range "
                                             f"[{lo:g}, {hi:g}]")
        return x
    return parse


def int_in(lo: int, hi: int):
    """argparse type: an integer in [lo, hi]."""
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
        if not lo <= n <= hi:
            raise argparse.ArgumentTypeError(f"{n} is outside the allowed range [{lo}, {hi}]")
        return n
    return parse


def float_range(text: str) -> np.ndarray:
    """argparse type: 'START:STOP:STEP' -> START, START+STEP, ..., STOP (inclusive)."""
    try:
        a, b, s = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:STOP:STEP, got {text!r}") from None
    if not (s > 0 and math.isfinite(a) and math.isfinite(b) and b >= a):
        raise argparse.ArgumentTypeError(f"need STEP > 0 and STOP >= START, got {text!r}")
    return np.round(np.arange(a, b + 0.5 * s, s), 12)


def json_clean(obj):
    """JSON-able copy: numpy scalars to Python, NaN/inf to null, tuples to lists."""
    if isinstance(obj, dict):
        return {str(k): json_clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_clean(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def dumps_json(obj, indent: int = 2) -> str:
    return json.dumps(json_clean(obj), indent=indent)


def run_command(args) -> int:
    """Run ``args.func(args)``: ductuav errors and Ctrl-C become one line on stderr."""
    try:
        return args.func(args)
    except DuctUAVError as exc:
        print(f"ductuav: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ductuav: interrupted", file=sys.stderr)
        return 130
