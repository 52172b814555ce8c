"""Compiled kernels of the flow solver: plain padded arrays in, plain arrays out (numba).

All velocity/pressure arrays are padded with ``ng`` ghost layers (grid.NG = 2); a padded index
``I = i + ng``. Face u(I) lies between cells I-1 and I (same padded indexing for p and nu).

Momentum predictor for u (v, w by cyclic permutation), flux form on the u control volume::

    u* = u + dt [ -(F_e - F_w + F_n - F_s + F_t - F_b) / h           advection
                  + (nu_e (u_E - u) - nu_w (u - u_W) + ...) / h^2     diffusion (nu + nu_t)
                  + f_u / rho - (p_I - p_{I-1}) / (rho h) ]           source, pressure (old)
    u  <- (1 - chi) u*                                                Brinkman, implicit limit

Advective flux at a control-volume face, advecting velocity ``a`` (average of the two
neighbouring normal velocities), advected ``q`` MUSCL-reconstructed upwind with the van Leer
limiter (TVD, second order where smooth)::

      q_{-1}   q_0  |  q_{+1}   q_{+2}        a >= 0: q_f = q_0 + ab/(a+b)|_(d-, d+)
                    ^ a                        a <  0: q_f = q_1 - ab/(a+b)|_(d+, d++)
                  F = a q_f                    (slope zero where the differences change sign)

Time integration is forward Euler: with a TVD reconstruction it is stable for
sum_d |u_d| dt / h <= 1/2, needs one projection per step (the FFT solve is the other half of
the cost) and the solver targets steady or slowly varying flows, where the first-order time
error vanishes with the time derivative. Smagorinsky eddy viscosity at cell centres::

    nu = nu_0 + (C_s h)^2 sqrt(2 S_ij S_ij)

(the viscous term uses div(nu grad u); the div(nu grad u^T) part is dropped, it vanishes for
constant nu and is small against the numerical dissipation of the upwind scheme.)

Body load bookkeeping: the momentum removed by the penalization of one step, rho chi u* dV, is
summed per part (force and moment about the origin) into ``loads[i, part, 0:6]``; dividing by
dt gives the force of the fluid on the solid (exact momentum bookkeeping).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def _flux(a, qm1, q0, qp1, qp2):
    """a * q_f with q_f the van Leer MUSCL value upwind of the face between q0 and qp1."""
    if a >= 0.0:
        d1 = q0 - qm1
        d2 = qp1 - q0
        s = 0.0
        if d1 * d2 > 0.0:
            s = d1 * d2 / (d1 + d2)
        return a * (q0 + s)
    d1 = qp1 - q0
    d2 = qp2 - qp1
    s = 0.0
    if d1 * d2 > 0.0:
        s = d1 * d2 / (d1 + d2)
    return a * (qp1 - s)


@njit(cache=True, parallel=True)
def eddy_viscosity(u, v, w, nu, nu0, cs, h, ng):
    """nu[I,J,K] = nu0 + (cs h)^2 |S| on the interior cells; returns max(nu) (ghosts untouched).

    Off-diagonal gradients at the cell centre from central differences of the cell-averaged
    face velocities, e.g. du/dy = (u_c(J+1) - u_c(J-1)) / 2h, u_c = (u_I + u_{I+1}) / 2.
    """
    nx = nu.shape[0] - 2 * ng
    ny = nu.shape[1] - 2 * ng
    nz = nu.shape[2] - 2 * ng
    c2 = (cs * h) ** 2
    ih = 1.0 / h
    q = 0.25 * ih
    numax = np.zeros(nx)
    for ii in prange(nx):
        I = ii + ng
        m = nu0
        for J in range(ng, ng + ny):
            for K in range(ng, ng + nz):
                dudx = (u[I + 1, J, K] - u[I, J, K]) * ih
                dvdy = (v[I, J + 1, K] - v[I, J, K]) * ih
                dwdz = (w[I, J, K + 1] - w[I, J, K]) * ih
                dudy = (u[I, J + 1, K] + u[I + 1, J + 1, K] - u[I, J - 1, K] - u[I + 1, J - 1, K]) * q  # noqa: E501
                dudz = (u[I, J, K + 1] + u[I + 1, J, K + 1] - u[I, J, K - 1] - u[I + 1, J, K - 1]) * q  # noqa: E501
                dvdx = (v[I + 1, J, K] + v[I + 1, J + 1, K] - v[I - 1, J, K] - v[I - 1, J + 1, K]) * q  # noqa: E501
                dvdz = (v[I, J, K + 1] + v[I, J + 1, K + 1] - v[I, J, K - 1] - v[I, J + 1, K - 1]) * q  # noqa: E501
                dwdx = (w[I + 1, J, K] + w[I + 1, J, K + 1] - w[I - 1, J, K] - w[I - 1, J, K + 1]) * q  # noqa: E501
                dwdy = (w[I, J + 1, K] + w[I, J + 1, K + 1] - w[I, J - 1, K] - w[I, J - 1, K + 1]) * q  # noqa: E501
                s2 = (2.0 * (dudx * dudx + dvdy * dvdy + dwdz * dwdz)
                      + (dudy + dvdx) ** 2 + (dudz + dwdx) ** 2 + (dvdz + dwdy) ** 2)
                val = nu0 + c2 * np.sqrt(s2)
                nu[I, J, K] = val
                if val > m:
                    m = val
        numax[ii] = m
    return numax.max()


@njit(cache=True, parallel=True)
def predict_u(u, v, w, p, nu, f, chi, lab, dt, h, rho, lo, ng, out, loads):
    """Predictor + penalization of u on all interior faces (boundary faces included)."""
    nf = u.shape[0] - 2 * ng
    ny = u.shape[1] - 2 * ng
    nz = u.shape[2] - 2 * ng
    ih = 1.0 / h
    ih2 = ih * ih
    irho = 1.0 / rho
    mdv = rho * h * h * h
    for ii in prange(nf):
        I = ii + ng
        for jj in range(ny):
            J = jj + ng
            y = lo[1] + (jj + 0.5) * h
            for kk in range(nz):
                K = kk + ng
                z = lo[2] + (kk + 0.5) * h
                c = u[I, J, K]
                fe = _flux(0.5 * (c + u[I + 1, J, K]), u[I - 1, J, K], c, u[I + 1, J, K], u[I + 2, J, K])  # noqa: E501
                fw = _flux(0.5 * (u[I - 1, J, K] + c), u[I - 2, J, K], u[I - 1, J, K], c, u[I + 1, J, K])  # noqa: E501
                fn = _flux(0.5 * (v[I - 1, J + 1, K] + v[I, J + 1, K]),
                           u[I, J - 1, K], c, u[I, J + 1, K], u[I, J + 2, K])
                fs = _flux(0.5 * (v[I - 1, J, K] + v[I, J, K]),
                           u[I, J - 2, K], u[I, J - 1, K], c, u[I, J + 1, K])
                ft = _flux(0.5 * (w[I - 1, J, K + 1] + w[I, J, K + 1]),
                           u[I, J, K - 1], c, u[I, J, K + 1], u[I, J, K + 2])
                fb = _flux(0.5 * (w[I - 1, J, K] + w[I, J, K]),
                           u[I, J, K - 2], u[I, J, K - 1], c, u[I, J, K + 1])
                n_e = nu[I, J, K]
                n_w = nu[I - 1, J, K]
                n_n = 0.25 * (nu[I - 1, J, K] + nu[I, J, K] + nu[I - 1, J + 1, K] + nu[I, J + 1, K])
                n_s = 0.25 * (nu[I - 1, J - 1, K] + nu[I, J - 1, K] + nu[I - 1, J, K] + nu[I, J, K])
                n_t = 0.25 * (nu[I - 1, J, K] + nu[I, J, K] + nu[I - 1, J, K + 1] + nu[I, J, K + 1])
                n_b = 0.25 * (nu[I - 1, J, K - 1] + nu[I, J, K - 1] + nu[I - 1, J, K] + nu[I, J, K])
                visc = (n_e * (u[I + 1, J, K] - c) - n_w * (c - u[I - 1, J, K])
                        + n_n * (u[I, J + 1, K] - c) - n_s * (c - u[I, J - 1, K])
                        + n_t * (u[I, J, K + 1] - c) - n_b * (c - u[I, J, K - 1])) * ih2
                dpdx = (p[I, J, K] - p[I - 1, J, K]) * ih
                us = c + dt * (visc - (fe - fw + fn - fs + ft - fb) * ih
                               + (f[ii, jj, kk] - dpdx) * irho)
                ch = chi[ii, jj, kk]
                if ch > 0.0:
                    m = mdv * ch * us
                    pt = lab[ii, jj, kk]
                    loads[ii, pt, 0] += m
                    loads[ii, pt, 4] += z * m
                    loads[ii, pt, 5] -= y * m
                    us = (1.0 - ch) * us
                out[I, J, K] = us


@njit(cache=True, parallel=True)
def predict_v(u, v, w, p, nu, f, chi, lab, dt, h, rho, lo, ng, out, loads):
    """Predictor + penalization of v (cyclic permutation of :func:`predict_u`)."""
    nx = v.shape[0] - 2 * ng
    nf = v.shape[1] - 2 * ng
    nz = v.shape[2] - 2 * ng
    ih = 1.0 / h
    ih2 = ih * ih
    irho = 1.0 / rho
    mdv = rho * h * h * h
    for ii in prange(nx):
        I = ii + ng
        x = lo[0] + (ii + 0.5) * h
        for jj in range(nf):
            J = jj + ng
            for kk in range(nz):
                K = kk + ng
                z = lo[2] + (kk + 0.5) * h
                c = v[I, J, K]
                fe = _flux(0.5 * (u[I + 1, J - 1, K] + u[I + 1, J, K]),
                           v[I - 1, J, K], c, v[I + 1, J, K], v[I + 2, J, K])
                fw = _flux(0.5 * (u[I, J - 1, K] + u[I, J, K]),
                           v[I - 2, J, K], v[I - 1, J, K], c, v[I + 1, J, K])
                fn = _flux(0.5 * (c + v[I, J + 1, K]), v[I, J - 1, K], c, v[I, J + 1, K], v[I, J + 2, K])  # noqa: E501
                fs = _flux(0.5 * (v[I, J - 1, K] + c), v[I, J - 2, K], v[I, J - 1, K], c, v[I, J + 1, K])  # noqa: E501
                ft = _flux(0.5 * (w[I, J - 1, K + 1] + w[I, J, K + 1]),
                           v[I, J, K - 1], c, v[I, J, K + 1], v[I, J, K + 2])
                fb = _flux(0.5 * (w[I, J - 1, K] + w[I, J, K]),
                           v[I, J, K - 2], v[I, J, K - 1], c, v[I, J, K + 1])
                n_n = nu[I, J, K]
                n_s = nu[I, J - 1, K]
                n_e = 0.25 * (nu[I, J - 1, K] + nu[I, J, K] + nu[I + 1, J - 1, K] + nu[I + 1, J, K])
                n_w = 0.25 * (nu[I - 1, J - 1, K] + nu[I - 1, J, K] + nu[I, J - 1, K] + nu[I, J, K])
                n_t = 0.25 * (nu[I, J - 1, K] + nu[I, J, K] + nu[I, J - 1, K + 1] + nu[I, J, K + 1])
                n_b = 0.25 * (nu[I, J - 1, K - 1] + nu[I, J, K - 1] + nu[I, J - 1, K] + nu[I, J, K])
                visc = (n_e * (v[I + 1, J, K] - c) - n_w * (c - v[I - 1, J, K])
                        + n_n * (v[I, J + 1, K] - c) - n_s * (c - v[I, J - 1, K])
                        + n_t * (v[I, J, K + 1] - c) - n_b * (c - v[I, J, K - 1])) * ih2
                dpdy = (p[I, J, K] - p[I, J - 1, K]) * ih
                vs = c + dt * (visc - (fe - fw + fn - fs + ft - fb) * ih
                               + (f[ii, jj, kk] - dpdy) * irho)
                ch = chi[ii, jj, kk]
                if ch > 0.0:
                    m = mdv * ch * vs
                    pt = lab[ii, jj, kk]
                    loads[ii, pt, 1] += m
                    loads[ii, pt, 3] -= z * m
                    loads[ii, pt, 5] += x * m
                    vs = (1.0 - ch) * vs
                out[I, J, K] = vs


@njit(cache=True, parallel=True)
def predict_w(u, v, w, p, nu, f, chi, lab, dt, h, rho, lo, ng, out, loads):
    """Predictor + penalization of w (cyclic permutation of :func:`predict_u`)."""
    nx = w.shape[0] - 2 * ng
    ny = w.shape[1] - 2 * ng
    nf = w.shape[2] - 2 * ng
    ih = 1.0 / h
    ih2 = ih * ih
    irho = 1.0 / rho
    mdv = rho * h * h * h
    for ii in prange(nx):
        I = ii + ng
        x = lo[0] + (ii + 0.5) * h
        for jj in range(ny):
            J = jj + ng
            y = lo[1] + (jj + 0.5) * h
            for kk in range(nf):
                K = kk + ng
                c = w[I, J, K]
                fe = _flux(0.5 * (u[I + 1, J, K - 1] + u[I + 1, J, K]),
                           w[I - 1, J, K], c, w[I + 1, J, K], w[I + 2, J, K])
                fw = _flux(0.5 * (u[I, J, K - 1] + u[I, J, K]),
                           w[I - 2, J, K], w[I - 1, J, K], c, w[I + 1, J, K])
                fn = _flux(0.5 * (v[I, J + 1, K - 1] + v[I, J + 1, K]),
                           w[I, J - 1, K], c, w[I, J + 1, K], w[I, J + 2, K])
                fs = _flux(0.5 * (v[I, J, K - 1] + v[I, J, K]),
                           w[I, J - 2, K], w[I, J - 1, K], c, w[I, J + 1, K])
                ft = _flux(0.5 * (c + w[I, J, K + 1]), w[I, J, K - 1], c, w[I, J, K + 1], w[I, J, K + 2])  # noqa: E501
                fb = _flux(0.5 * (w[I, J, K - 1] + c), w[I, J, K - 2], w[I, J, K - 1], c, w[I, J, K + 1])  # noqa: E501
                n_t = nu[I, J, K]
                n_b = nu[I, J, K - 1]
                n_e = 0.25 * (nu[I, J, K - 1] + nu[I, J, K] + nu[I + 1, J, K - 1] + nu[I + 1, J, K])
                n_w = 0.25 * (nu[I - 1, J, K - 1] + nu[I - 1, J, K] + nu[I, J, K - 1] + nu[I, J, K])
                n_n = 0.25 * (nu[I, J, K - 1] + nu[I, J, K] + nu[I, J + 1, K - 1] + nu[I, J + 1, K])
                n_s = 0.25 * (nu[I, J - 1, K - 1] + nu[I, J - 1, K] + nu[I, J, K - 1] + nu[I, J, K])
                visc = (n_e * (w[I + 1, J, K] - c) - n_w * (c - w[I - 1, J, K])
                        + n_n * (w[I, J + 1, K] - c) - n_s * (c - w[I, J - 1, K])
                        + n_t * (w[I, J, K + 1] - c) - n_b * (c - w[I, J, K - 1])) * ih2
                dpdz = (p[I, J, K] - p[I, J, K - 1]) * ih
                ws = c + dt * (visc - (fe - fw + fn - fs + ft - fb) * ih
                               + (f[ii, jj, kk] - dpdz) * irho)
                ch = chi[ii, jj, kk]
                if ch > 0.0:
                    m = mdv * ch * ws
                    pt = lab[ii, jj, kk]
                    loads[ii, pt, 2] += m
                    loads[ii, pt, 3] += y * m
                    loads[ii, pt, 4] -= x * m
                    ws = (1.0 - ch) * ws
                out[I, J, K] = ws


@njit(cache=True, parallel=True)
def divergence(u, v, w, h, ng, out):
    """out[i,j,k] = (u_{I+1} - u_I + v_{J+1} - v_J + w_{K+1} - w_K) / h (interior cells)."""
    nx, ny, nz = out.shape
    ih = 1.0 / h
    for i in prange(nx):
        I = i + ng
        for j in range(ny):
            J = j + ng
            for k in range(nz):
                K = k + ng
                out[i, j, k] = (u[I + 1, J, K] - u[I, J, K] + v[I, J + 1, K] - v[I, J, K]
                                + w[I, J, K + 1] - w[I, J, K]) * ih


@njit(cache=True, parallel=True)
def project(u, v, w, p, phi, c, gs, ng):
    """u -= c grad(phi) on all interior faces, p += phi; c = dt / (rho h).

    phi (nx, ny, nz) is the pressure increment; the ghost value outside the boundary face
    (axis a, side s: 0 low, 1 high) is gs[a, s] times phi of the cell inside: gs = -1 on open
    faces (phi = 0 on the face, the boundary gradient is 2 phi / h), gs = +1 on walls and
    velocity inlets (d phi / dn = 0, no correction).
    """
    nx, ny, nz = phi.shape
    for i in prange(nx + 1):
        I = i + ng
        for j in range(ny):
            J = j + ng
            for k in range(nz):
                pr = phi[i, j, k] if i < nx else gs[0, 1] * phi[nx - 1, j, k]
                pl = phi[i - 1, j, k] if i > 0 else gs[0, 0] * phi[0, j, k]
                u[I, J, k + ng] -= c * (pr - pl)
    for i in prange(nx):
        I = i + ng
        for j in range(ny + 1):
            J = j + ng
            for k in range(nz):
                pr = phi[i, j, k] if j < ny else gs[1, 1] * phi[i, ny - 1, k]
                pl = phi[i, j - 1, k] if j > 0 else gs[1, 0] * phi[i, 0, k]
                v[I, J, k + ng] -= c * (pr - pl)
    for i in prange(nx):
        I = i + ng
        for j in range(ny):
            J = j + ng
            for k in range(nz + 1):
                pr = phi[i, j, k] if k < nz else gs[2, 1] * phi[i, j, nz - 1]
                pl = phi[i, j, k - 1] if k > 0 else gs[2, 0] * phi[i, j, 0]
                w[I, J, k + ng] -= c * (pr - pl)
            for k in range(nz):
                p[I, J, k + ng] += phi[i, j, k]


@njit(cache=True, parallel=True)
def max_abs_sum(u, v, w, ng):
    """max over cells of |u_c| + |v_c| + |w_c| (face maxima of the cell); inf if any NaN."""
    nx = u.shape[0] - 2 * ng - 1
    ny = u.shape[1] - 2 * ng
    nz = u.shape[2] - 2 * ng
    out = np.zeros(nx)
    for i in prange(nx):
        I = i + ng
        m = 0.0
        bad = False
        for J in range(ng, ng + ny):
            for K in range(ng, ng + nz):
                s = (max(abs(u[I, J, K]), abs(u[I + 1, J, K]))
                     + max(abs(v[I, J, K]), abs(v[I, J + 1, K]))
                     + max(abs(w[I, J, K]), abs(w[I, J, K + 1])))
                if s > m:
                    m = s
                elif s != s:
                    bad = True
        out[i] = np.inf if bad else m
    return out.max()
