"""Make the bundled multi-Reynolds polars ``goe527_multi_re.csv`` and ``d1a_blended_multi_re.csv``.

Levels: Re = 70,000 x 1.2^k, k = -5 .. 8 (28,132 .. 300,987, 14 levels, even in ln Re), so
that the thesis's design Re 7e4 (Halwick 2012 sec. 2.2.3) is a level and the reference.

* GOE 527 (the D1A tip section): NeuralFoil (xxlarge, n_crit 9) at each level, the generator
  of ``ductuav polar`` (:func:`ductuav.airfoil.neuralfoil_gen.generate_neuralfoil_polar`).
  Its 7e4 block is the bundled one-Re ``goe527_re70k.csv``.
* D1A blend: the thesis's polar is a 50/50 blend of GOE 527 and the D1A tip section at Re 7e4
  and is known only through its stated features (``d1a_blended.csv``, made by
  ``scripts/make_d1a_polar.py``). Its Re dependence is taken from GOE 527 at the same alpha:
      cl(alpha, Re) = cl_d1a(alpha) + [cl_goe(alpha, Re) - cl_goe(alpha, 7e4)]
      cd(alpha, Re) = cd_d1a(alpha) * cd_goe(alpha, Re) / cd_goe(alpha, 7e4)
  so the 7e4 block is ``d1a_blended.csv`` itself. An assumption (the tip section's own Re
  dependence is unknown), stated in the file; no force measurement enters either polar.

Needs the ``polars`` extra (NeuralFoil). Usage: ``python scripts/make_multi_re_polars.py
[--out-dir DIR]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ductuav.airfoil.csvpolar import (
    format_polar_csv,
    parse_polar_csv,
    read_polar_csv,
    write_text_atomic,
)
from ductuav.airfoil.neuralfoil_gen import generate_neuralfoil_polar

POLAR_DIR = Path(__file__).resolve().parents[1] / "src/ductuav/data/polars"
REFERENCE_RE = 70_000.0
LEVELS = np.round(REFERENCE_RE * 1.2 ** np.arange(-5, 9))
N_CRIT, MODEL_SIZE = 9.0, "xxlarge"


def goe527_csv() -> str:
    note = {"thesis_note": "GOE 527 (D1A tip section per Halwick 2012 sec. 2.2.3)",
            "generated_by": "scripts/make_multi_re_polars.py (levels 7e4 x 1.2^k, k = -5..8)"}
    return generate_neuralfoil_polar("goe527", reynolds=LEVELS, n_crit=N_CRIT,
                                     model_size=MODEL_SIZE, extra_metadata=note,
                                     reference_reynolds=REFERENCE_RE)


def d1a_blend_csv(goe_text: str) -> str:
    d1a = read_polar_csv(POLAR_DIR / "d1a_blended.csv").blocks[0]
    goe = parse_polar_csv(goe_text, "goe527_multi_re.csv")
    ref = next(b for b in goe.blocks if b.reynolds == REFERENCE_RE)
    if not all(np.array_equal(b.alpha_deg, d1a.alpha_deg) for b in goe.blocks):
        raise RuntimeError("GOE 527 and d1a_blended alpha grids differ")
    cl = np.concatenate([d1a.cl + (b.cl - ref.cl) for b in goe.blocks])
    cd = np.concatenate([d1a.cd * b.cd / ref.cd for b in goe.blocks])
    meta = {
        "reynolds": f"{REFERENCE_RE:.0f}",
        "source": "d1a_blended (Halwick 2012 sec. 2.2.3 stated features at Re 7e4) with the Re "
                  "dependence of NeuralFoil GOE 527 at the same alpha: cl + [cl_goe(Re) - "
                  "cl_goe(7e4)], cd x cd_goe(Re) / cd_goe(7e4)",
        "airfoil": d1a.metadata.get("airfoil", "D1A blade section"),
        "generator": "scripts/make_multi_re_polars.py",
        "re_dependence_from": goe.source,
        "assumption": "the blend's Re dependence is GOE 527's (the D1A tip section's is unknown)",
        "reynolds_levels": " ".join(f"{re:.0f}" for re in LEVELS),
    }
    alpha = np.tile(d1a.alpha_deg, LEVELS.size)
    return format_polar_csv(alpha, cl, cd, meta, reynolds=np.repeat(LEVELS, d1a.alpha_deg.size))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", type=Path, default=POLAR_DIR)
    args = parser.parse_args(argv)
    goe = goe527_csv()
    for name, text in (("goe527_multi_re.csv", goe), ("d1a_blended_multi_re.csv",
                                                       d1a_blend_csv(goe))):
        print(f"wrote {write_text_atomic(args.out_dir / name, text)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
