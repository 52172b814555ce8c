"""Compiled loops: casadi C code of one function, looped in C, loaded with ctypes.

casadi's ``mapaccum``/``map`` of the flight model spend most of their time in the generic
B-spline evaluation of the table and the virtual machine; here the loop runs in C around the
function's generated code (``casadi.CodeGenerator``, with a faster B-spline evaluation)::

    int ductuav_loop(const double *X0, const double *U, const double *W, double *Y, long n)

:class:`CompiledRollout` chains a step (x, u, w) -> x_next: Y[i] = f(Y[i-1], U[i], W[i]) from
X0 = x0; :class:`CompiledMap` maps a function (x, u, w) -> y: Y[i] = f(X0[i], U[i], W[i]).
All arrays row-major: U (n, nu), W (n, nw), Y (n, ny). The shared library is compiled once with the
system C compiler (``$CC``, default ``gcc``, ``-O3``) into a cache folder keyed by the SHA-256 of
the generated source (``$DUCTUAV_CACHE`` or ``~/.cache/ductuav``), written atomically so parallel
processes never load a half-written file.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

from ..io import atomic_path

# A faster drop-in for casadi's generated ``casadi_nd_boor_eval`` (tensor-product B-spline at
# one point): the span by bisection and the p + 1 non-zero basis values by the Cox-de Boor
# triangle (Piegl & Tiller, The NURBS Book, algorithm A2.2: p(p+1)/2 divisions instead of
# casadi's generic de Boor sweep), then the same contraction order as casadi's
# ``casadi_tensor_ttv``. Same knots, coefficients and semantics (0 outside the knot span, the
# last knot belongs to the last span), so the results agree with casadi's to round-off. Up to
# 4 dimensions of degree <= 3; anything else goes to the original (kept as ``_generic``).
_BOOR_FAST = r"""
void casadi_nd_boor_eval(casadi_real* ret, casadi_int n_dims, const casadi_real* all_knots,
    const casadi_int* offset, const casadi_int* all_degree, const casadi_int* strides,
    const casadi_real* c, casadi_int m, const casadi_real* all_x,
    const casadi_int* lookup_mode, casadi_int* iw, casadi_real* w) {
  casadi_real N[4][4], left[4], right[4], saved, temp, w3, w32, w321, ww;
  casadi_int k, j, r, i0, i1, i2, i3, p[4], st[4], sd[4], lo, hi, mid, s, nb, nk, o3, o32, o321;
  const casadi_real *U, *cf;
  if (n_dims > 4) {
    DUCTUAV_GENERIC(ret, n_dims, all_knots, offset, all_degree, strides, c, m, all_x,
                    lookup_mode, iw, w);
    return;
  }
  for (k = 0; k < 4; ++k) { p[k] = 0; st[k] = 0; sd[k] = 0; N[k][0] = 1; }
  for (k = 0; k < n_dims; ++k) {
    U = all_knots + offset[k];
    nk = offset[k + 1] - offset[k];
    p[k] = all_degree[k];
    nb = nk - p[k] - 1;
    if (p[k] > 3) {
      DUCTUAV_GENERIC(ret, n_dims, all_knots, offset, all_degree, strides, c, m, all_x,
                      lookup_mode, iw, w);
      return;
    }
    if (!(all_x[k] >= U[0] && all_x[k] <= U[nk - 1])) return;
    lo = p[k]; hi = nb;             /* span s in [p, nb - 1]: U[s] <= x < U[s + 1] */
    while (hi - lo > 1) {
      mid = (lo + hi) / 2;
      if (all_x[k] < U[mid]) hi = mid; else lo = mid;
    }
    s = lo;
    N[k][0] = 1;
    for (j = 1; j <= p[k]; ++j) {
      left[j] = all_x[k] - U[s + 1 - j];
      right[j] = U[s + j] - all_x[k];
      saved = 0;
      for (r = 0; r < j; ++r) {
        temp = N[k][r] / (right[r + 1] + left[j - r]);
        N[k][r] = saved + right[r + 1] * temp;
        saved = left[j - r] * temp;
      }
      N[k][j] = saved;
    }
    st[k] = s - p[k];
    sd[k] = k == 0 ? m : strides[k];
  }
  for (i3 = 0; i3 <= p[3]; ++i3) {
    w3 = N[3][i3]; o3 = (st[3] + i3) * sd[3];
    for (i2 = 0; i2 <= p[2]; ++i2) {
      w32 = w3 * N[2][i2]; o32 = o3 + (st[2] + i2) * sd[2];
      for (i1 = 0; i1 <= p[1]; ++i1) {
        w321 = w32 * N[1][i1]; o321 = o32 + (st[1] + i1) * sd[1];
        for (i0 = 0; i0 <= p[0]; ++i0) {
          ww = w321 * N[0][i0];
          cf = c + o321 + (st[0] + i0) * m;
          for (j = 0; j < m; ++j) ret[j] += ww * cf[j];
        }
      }
    }
  }
}
"""

_LOOP = r"""
#include <stdlib.h>
int ductuav_loop(const casadi_real *X0, const casadi_real *U, const casadi_real *W,
                 casadi_real *X, long n) {
  casadi_int sz_arg, sz_res, sz_iw, sz_w;
  const casadi_real *arg[8];
  casadi_real *res[8];
  casadi_int *iw;
  casadi_real *w;
  const casadi_real *x = X0;
  long i;
  int flag = 0, mem;
  STEP_work(&sz_arg, &sz_res, &sz_iw, &sz_w);
  if (sz_arg > 8 || sz_res > 8) return -2;
  iw = (casadi_int *) malloc(sizeof(casadi_int) * (sz_iw > 0 ? sz_iw : 1));
  w = (casadi_real *) malloc(sizeof(casadi_real) * (sz_w > 0 ? sz_w : 1));
  if (!iw || !w) { free(iw); free(w); return -3; }
  STEP_incref();
  mem = STEP_checkout();
  for (i = 0; i < n && !flag; ++i) {
    arg[0] = CHAIN ? x : X0 + i * NIN; arg[1] = U + i * NU; arg[2] = W + i * NW;
    res[0] = X + i * NX;
    flag = STEP(arg, res, iw, w, mem);
    x = X + i * NX;
  }
  STEP_release(mem);
  STEP_decref();
  free(iw); free(w);
  return flag;
}
"""


class CompileError(RuntimeError):
    """The C compiler is missing or failed."""


def cache_dir() -> Path:
    """Folder of the compiled libraries: ``$DUCTUAV_CACHE`` or ``~/.cache/ductuav``."""
    return Path(os.environ.get("DUCTUAV_CACHE", Path.home() / ".cache" / "ductuav"))


def _generated(*fns: ca.Function) -> str:
    """casadi C code of ``fns`` with the fast B-spline evaluation."""
    cg = ca.CodeGenerator("ductuav_generated", {"with_header": False, "casadi_real": "double"})
    for f in fns:
        cg.add(f)
    return _fast_boor(cg.dump())


def _source(step: ca.Function, chain: bool) -> str:
    name = step.name()
    code = _generated(step)
    loop = (_LOOP.replace("STEP", name).replace("CHAIN", "1" if chain else "0")
            .replace("NU", str(step.size1_in(1))).replace("NW", str(step.size1_in(2)))
            .replace("NIN", str(step.size1_in(0))).replace("NX", str(step.size1_out(0))))
    return code + loop


def _fast_boor(code: str) -> str:
    """Swap casadi's ``casadi_nd_boor_eval`` for :data:`_BOOR_FAST` (unchanged code when the
    generated source does not have the expected form)."""
    head = "void casadi_nd_boor_eval("
    i = code.find(head)
    j = code.find("\n}\n", i)
    if i < 0 or j < 0 or code.count(head) != 1:
        return code
    generic = code[i:j + 3].replace(head, "static void ductuav_boor_generic(", 1)
    fast = _BOOR_FAST.replace("DUCTUAV_GENERIC", "ductuav_boor_generic")
    return code[:i] + generic + fast + code[j + 3:]


def _compile(src: str) -> Path:
    digest = hashlib.sha256(src.encode()).hexdigest()[:20]
    out = cache_dir() / f"ductuav_{digest}.so"
    if out.is_file():
        return out
    cc = os.environ.get("CC", "gcc")
    if shutil.which(cc) is None:
        raise CompileError(f"no C compiler {cc!r} on PATH (set $CC)")
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out.parent) as tmp, atomic_path(out) as so_tmp:
        c_file = Path(tmp) / "generated.c"
        c_file.write_text(src)
        proc = subprocess.run([cc, "-O3", "-fPIC", "-shared", "-o", str(so_tmp), str(c_file),
                               "-lm"], capture_output=True, text=True)
        if proc.returncode != 0:
            raise CompileError(f"{cc} failed ({proc.returncode}): {proc.stderr[-2000:]}")
    return out


class _CompiledLoop:
    chain = True

    def __init__(self, fn: ca.Function):
        if fn.n_in() != 3 or fn.n_out() != 1:
            raise ValueError(f"{fn.name()}: a compiled loop needs (x, u, w) -> y")
        self.nx, self.nu, self.nw = fn.size1_in(0), fn.size1_in(1), fn.size1_in(2)
        self.ny = fn.size1_out(0)
        if self.chain and self.ny != self.nx:
            raise ValueError(f"{fn.name()}: a rollout step maps x ({self.nx}) to x ({self.ny})")
        self.path = _compile(_source(fn, self.chain))
        self._lib = ctypes.CDLL(str(self.path))
        f = self._lib.ductuav_loop
        dp = ctypes.POINTER(ctypes.c_double)
        f.argtypes = [dp, dp, dp, dp, ctypes.c_long]
        f.restype = ctypes.c_int
        self._fn = f

    def _run(self, X0, U, W, n) -> np.ndarray:
        Y = np.empty((n, self.ny))
        dp = ctypes.POINTER(ctypes.c_double)
        flag = self._fn(X0.ctypes.data_as(dp), U.ctypes.data_as(dp), W.ctypes.data_as(dp),
                        Y.ctypes.data_as(dp), n)
        if flag != 0:
            raise RuntimeError(f"compiled loop {self.path.name} failed with code {flag}")
        return Y

    def _check(self, U, W, n):
        U = np.ascontiguousarray(U, float)
        W = np.ascontiguousarray(W, float)
        if U.shape != (n, self.nu) or W.shape != (n, self.nw):
            raise ValueError(f"U (n, {self.nu}) and W (n, {self.nw}) expected, got {U.shape}, "
                             f"{W.shape}")
        return U, W


class CompiledRollout(_CompiledLoop):
    """``rollout(x0, U, W) -> X`` of a casadi step Function (x, u, w) -> x_next, in C.

    Raises :class:`CompileError` when no compiler is available or compilation fails.
    """

    def __call__(self, x0, U, W) -> np.ndarray:
        """X (n, nx): the states after each of the n steps (x0 excluded)."""
        x0 = np.ascontiguousarray(x0, float).ravel()
        n = np.shape(U)[0]
        if x0.size != self.nx:
            raise ValueError(f"rollout: x0 ({self.nx},) expected, got {x0.shape}")
        U, W = self._check(U, W, n)
        return self._run(x0, U, W, n)


class CompiledMap(_CompiledLoop):
    """``f(X, U, W) -> Y`` of a casadi Function (x, u, w) -> y at n points (rows), in C."""

    chain = False

    def __call__(self, X, U, W) -> np.ndarray:
        X = np.ascontiguousarray(X, float)
        n = X.shape[0]
        if X.shape != (n, self.nx):
            raise ValueError(f"X (n, {self.nx}) expected, got {X.shape}")
        U, W = self._check(U, W, n)
        return self._run(X, U, W, n)


def compiled_function(fn: ca.Function) -> ca.Function:
    """``fn`` and its ``jac_<name>`` compiled to C with the fast B-spline, loaded back as a
    casadi ``external`` with the same name and signature: first derivatives come from the
    compiled Jacobian (no second derivatives: for L-BFGS solvers). Raises :class:`CompileError`.
    """
    return ca.external(fn.name(), str(_compile(_generated(fn, fn.jacobian()))))
