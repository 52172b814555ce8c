"""The rerun viewer layout for ductuav flights (a thin wrapper over
:func:`ductuav.viz.rerun_log.make_blueprint`).

    python viz/blueprint.py --save layout.rbl      # write the blueprint alone
    python viz/blueprint.py --connect              # send it to a running viewer

From Python: ``from ductuav.viz.rerun_log import make_blueprint``.
"""

from __future__ import annotations

import argparse

from ductuav.viz.rerun_log import APP_ID, make_blueprint

__all__ = ["blueprint", "make_blueprint"]


def blueprint(fan_names=("front", "aft")):
    """The default layout for a vehicle with these fans."""
    return make_blueprint(tuple(fan_names))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fans", nargs="+", default=["front", "aft"], help="fan names")
    dest = ap.add_mutually_exclusive_group(required=True)
    dest.add_argument("--save", metavar="FILE.rbl", help="write the blueprint to a file")
    dest.add_argument("--connect", nargs="?", const="", metavar="URL",
                      help="send it to a running viewer (default address)")
    args = ap.parse_args(argv)
    bp = blueprint(args.fans)
    if args.save:
        bp.save(APP_ID, args.save)
    else:
        bp.connect_grpc(APP_ID, url=args.connect or None)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
