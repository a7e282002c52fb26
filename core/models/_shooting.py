"""Single-shooting residuals of an RC model over data segments, and their exact Jacobian.

The unknowns are ``theta = [z, x0 of segment 0, x0 of segment 1, ...]``: the free parameters in
log scale ``z = log(p / p_ref)`` and, per segment, the initial states that are not held fixed.
Each segment is simulated with the first-order-hold discretisation (:mod:`._sensitivity`), and
the forward sensitivities ``S_k = dx_k/dtheta`` follow ``S_k+1 = Ad S_k + dAd x_k + dBd u_k +
dE0 d_k + dE1 d_k+1``. Both recursions run in modal coordinates (``Ad = V diag(mu) V^-1``), where
they decouple into scalar first-order recursions, one per mode, run for every mode and every
parameter at once (one vectorised update per time step); the sensitivities to the initial
state are powers ``mu^k`` in closed form. The products with the input and output matrices are
single matrix products over the whole time axis.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

from core.models._data import Grid
from core.models._sensitivity import Linearization, divided_differences, modal, scalar_phis


def _scan(mu: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """In place: ``Q_k += mu * Q_k-1`` along axis 0 (``mu`` broadcast over the last axis).

    A states array (2-D) goes mode by mode through ``scipy.signal.lfilter`` (a C loop); the
    sensitivities (3-D, many columns per mode) step all modes at once per time step, which is
    faster there than one filter call per mode."""
    if Q.ndim == 2:
        Qt = np.ascontiguousarray(Q.T)
        for i, m in enumerate(mu):
            Q[:, i] = lfilter([1.0], [1.0, -m], Qt[i])
        return Q
    for k in range(1, len(Q)):
        Q[k] += mu * Q[k - 1]
    return Q


class Shooting:
    """Residuals ``r(theta)`` (masked output errors, segment after segment, time-major) and the
    Jacobian ``dr/dtheta`` for segments ``grids`` of one model.

    free_idx: table positions of the free parameters; p_ref: their reference values (``z = 0``);
    fixed_x0: ``{state index: K}`` initial states held fixed in every segment.
    """

    def __init__(self, model, grids: list[Grid], free_idx, p_ref, fixed_x0: dict[int, float]):
        self.model = model
        self.grids = grids
        self.lin = Linearization(model, free_idx, grids[0].outputs)
        self.free_idx = list(free_idx)
        self.p_ref = np.asarray(p_ref, dtype=float)
        self.p_base = model.p.copy()
        self.nz = len(free_idx)
        nx = len(model.states)
        self.nx = nx
        self.free_x0 = [i for i in range(nx) if i not in fixed_x0]
        self.x0_fixed = np.array([fixed_x0.get(i, 0.0) for i in range(nx)])
        self.nfx = len(self.free_x0)
        self.ntheta = self.nz + self.nfx * len(grids)
        self.ny = len(grids[0].outputs)
        self.nrows = sum(len(g.index) for g in grids) * self.ny
        self._cache: dict = {}

    def pfull(self, z: np.ndarray) -> np.ndarray:
        p = self.p_base.copy()
        p[self.free_idx] = self.p_ref * np.exp(z)
        return p

    def x0_of(self, theta: np.ndarray, s: int) -> np.ndarray:
        x = self.x0_fixed.copy()
        a = self.nz + s * self.nfx
        x[self.free_x0] = theta[a : a + self.nfx]
        return x

    # discretisation ----------------------------------------------------------------------------
    def _discrete(self, z: np.ndarray, derivatives: bool):
        key = (z.tobytes(), derivatives)
        if key in self._cache:
            return self._cache[key]
        p = self.pfull(z)
        mats, dmats = self.lin(p, derivatives)
        A, B, E = mats[:3]
        lam, V, Vi = modal(A, self.lin.caps(p))
        per_dt = {}
        for dt in {g.dt for g in self.grids}:
            x = lam * dt
            (ex, p1, p2), _ = scalar_phis(x, derivatives=False)
            # input matrices in modal coordinates: Vi Bd = dt diag(phi1) Vi B, ...
            ViB, ViE = Vi @ B, Vi @ E
            Bm = dt * p1[:, None] * ViB
            E1m = dt * p2[:, None] * ViE
            E0m = dt * p1[:, None] * ViE - E1m
            d = None
            if derivatives:
                dA, dB, dE = dmats[:3]
                W = Vi @ (dA * dt) @ V  # (nz, n, n) modal direction
                F0, F1, F2 = divided_differences(x)
                # Vi dAd V = W o F0 (so Vi dAd = (W o F0) Vi), and alike for phi1, phi2
                dAdm = (W * F0) @ Vi
                dP1m = (W * F1) @ ViB, (W * F1) @ ViE
                dP2m = (W * F2) @ ViE
                ViDB, ViDE = Vi @ dB, Vi @ dE
                dBm = dt * (dP1m[0] + p1[:, None] * ViDB)
                dE1m = dt * (dP2m + p2[:, None] * ViDE)
                dE0m = dt * (dP1m[1] + p1[:, None] * ViDE) - dE1m
                d = (dAdm, dBm, dE0m, dE1m)
            Gm = np.hstack([Bm, E0m, E1m])  # modal input matrix for [u_k, d_k, d_k+1]
            if d is not None:
                # Mall[c, j * nx + a] = d(modal row a of [Ad | Bd | E0 | E1])/dz_j, column c
                dall = np.concatenate(d, axis=2)  # (nz, nx, nx + nu + 2 nd)
                d = dall.transpose(2, 0, 1).reshape(dall.shape[2], -1)
            per_dt[dt] = (ex, x, Gm, d)
        dout = None
        if dmats is not None:  # Mout[c, j * ny + o] = d(row o of [C | D | F])/dz_j, column c
            dcdf = np.concatenate(dmats[3:], axis=2)  # (nz, ny, nx + nu + nd)
            dout = dcdf.transpose(2, 0, 1).reshape(dcdf.shape[2], -1)
            if not dout.any():  # temperature outputs: C, D, F do not depend on the parameters
                dout = None
        out = (V, Vi, mats[3:], dout, per_dt)
        if len(self._cache) > 8:
            self._cache.clear()
        self._cache[key] = out
        return out

    # simulation --------------------------------------------------------------------------------
    def _segment(self, theta, s: int, disc, jacobian: bool):
        g = self.grids[s]
        V, Vi, (C, Du, Fd), dout, per_dt = disc
        mu, xdt, Gm, dall = per_dt[g.dt]
        U, D = g.U, g.D
        N1, nx, ny, nz = len(U), self.nx, self.ny, self.nz
        Wk = np.hstack([U[:-1], D[:-1], D[1:]])  # inputs of each step
        Q = np.empty((N1, nx))
        Q[0] = Vi @ self.x0_of(theta, s)
        Q[1:] = Wk @ Gm.T
        X = _scan(mu, Q) @ V.T
        UD = np.hstack([U, D])
        Yhat = X @ C.T + UD @ np.hstack([Du, Fd]).T
        r = ((Yhat - g.Y) * g.mask).ravel()
        if not jacobian:
            return r, X, None
        CV = C @ V
        R = np.zeros((N1, nz, nx))
        R[1:] = (np.hstack([X[:-1], Wk]) @ dall).reshape(N1 - 1, nz, nx)
        Sz = _scan(mu, R)  # modal sensitivities to z
        Jz = (Sz.reshape(-1, nx) @ CV.T).reshape(N1, nz, ny)
        if dout is not None:
            Jz += (np.hstack([X, UD]) @ dout).reshape(N1, nz, ny)
        # sensitivity to the free initial states: mu^k times the modal image of a unit state
        powers = np.exp(np.arange(N1)[:, None] * xdt[None, :])  # (N1, nx), mu^k > 0
        basis = Vi[:, self.free_x0].T  # (nfx, nx)
        Jx = ((powers[:, None, :] * basis[None]).reshape(-1, nx) @ CV.T).reshape(N1, -1, ny)
        J = np.concatenate([Jz, Jx], axis=1).transpose(0, 2, 1) * g.mask[:, :, None]
        return r, X, J.reshape(N1 * ny, -1)

    def residuals(self, theta: np.ndarray) -> np.ndarray:
        disc = self._discrete(theta[: self.nz], False)
        return np.concatenate(
            [self._segment(theta, s, disc, False)[0] for s in range(len(self.grids))]
        )

    def states(self, theta: np.ndarray) -> list[np.ndarray]:
        """Simulated states of every segment at ``theta``."""
        disc = self._discrete(theta[: self.nz], False)
        return [self._segment(theta, s, disc, False)[1] for s in range(len(self.grids))]

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        return self(theta)[1]

    def __call__(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        disc = self._discrete(theta[: self.nz], True)
        rs, J = [], np.zeros((self.nrows, self.ntheta))
        row = 0
        for s in range(len(self.grids)):
            r, _, Js = self._segment(theta, s, disc, True)
            rs.append(r)
            n = len(r)
            J[row : row + n, : self.nz] = Js[:, : self.nz]
            a = self.nz + s * self.nfx
            J[row : row + n, a : a + self.nfx] = Js[:, self.nz :]
            row += n
        return np.concatenate(rs), J
