"""Single-shooting residuals of an RC model over data segments, and their exact Jacobian.

The unknowns are ``theta = [z, x0 of segment 0, x0 of segment 1, ...]``: the free parameters in
log scale ``z = log(p / p_ref)`` and, per segment, the initial states that are not held fixed.
Each segment is simulated with the first-order-hold discretisation (:mod:`._sensitivity`), and
the forward sensitivities ``S_k = dx_k/dtheta`` follow ``S_k+1 = Ad S_k + dAd x_k + dBd u_k +
dE0 d_k + dE1 d_k+1``. Both recursions run in modal coordinates (``Ad = V diag(mu) V^-1``), where
they decouple into first-order filters, one per mode, evaluated by ``scipy.signal.lfilter``
over the whole time axis at once: no Python loop over time steps.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

from core.models._data import Grid
from core.models._sensitivity import Linearization, divided_differences, modal, scalar_phis


def _filter_modes(mu: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """``y_0 = Q_0``, ``y_k = mu * y_k-1 + Q_k`` along axis 0, mode by mode (last axis)."""
    out = np.empty_like(Q)
    for i, m in enumerate(mu):
        out[..., i] = lfilter([1.0], [1.0, -m], Q[..., i], axis=0)
    return out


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
        lam, V, Vi = modal(A, p[self.lin.cap_idx])
        per_dt = {}
        for dt in {g.dt for g in self.grids}:
            x = lam * dt
            (ex, p1, p2), _ = scalar_phis(x)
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
            per_dt[dt] = (ex, Bm, E0m, E1m, d)
        out = (V, Vi, mats[3:], None if dmats is None else dmats[3:], per_dt)
        if len(self._cache) > 8:
            self._cache.clear()
        self._cache[key] = out
        return out

    # simulation --------------------------------------------------------------------------------
    def _segment(self, theta, s: int, disc, jacobian: bool):
        g = self.grids[s]
        V, Vi, (C, Du, Fd), dout, per_dt = disc
        mu, Bm, E0m, E1m, d = per_dt[g.dt]
        U, D = g.U, g.D
        x0 = self.x0_of(theta, s)
        Q = np.empty((len(U), self.nx))
        Q[0] = Vi @ x0
        Q[1:] = U[:-1] @ Bm.T + D[:-1] @ E0m.T + D[1:] @ E1m.T
        Xi = _filter_modes(mu, Q)  # modal states
        X = Xi @ V.T
        Yhat = X @ C.T + U @ Du.T + D @ Fd.T
        r = ((Yhat - g.Y) * g.mask).ravel()
        if not jacobian:
            return r, X, None
        dAdm, dBm, dE0m, dE1m = d
        nz, nfx = self.nz, self.nfx
        nt = nz + nfx
        R = np.zeros((len(U), nt, self.nx))
        # (nz, N, nx) -> (N, nz, nx): modal sensitivity inputs of the parameters
        Rz = X[:-1] @ dAdm.transpose(0, 2, 1) + U[:-1] @ dBm.transpose(0, 2, 1)
        Rz += D[:-1] @ dE0m.transpose(0, 2, 1) + D[1:] @ dE1m.transpose(0, 2, 1)
        R[1:, :nz] = Rz.transpose(1, 0, 2)
        R[0, nz + np.arange(nfx)] = Vi[:, self.free_x0].T  # dx0/dx0_free in modal coordinates
        Sm = _filter_modes(mu, R)  # (N+1, nt, nx) modal sensitivities
        CV = C @ V
        J = Sm @ CV.T  # (N+1, nt, ny)
        dC, dDu, dFd = dout
        dY = X @ dC.transpose(0, 2, 1) + U @ dDu.transpose(0, 2, 1) + D @ dFd.transpose(0, 2, 1)
        J[:, :nz, :] += dY.transpose(1, 0, 2)
        J = J.transpose(0, 2, 1) * g.mask[:, :, None]  # (N+1, ny, nt)
        return r, X, J.reshape(-1, nt)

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
