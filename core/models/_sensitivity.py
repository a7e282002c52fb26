"""The exact discretisation of an RC model and its derivatives wrt the parameters, numerically.

Estimation needs, at every iterate, the first-order-hold matrices ``Ad, Bd, E0, E1`` of
:meth:`RCModel.discretize_foh` and their derivatives wrt the free parameters (in log scale).
No symbolic graph is built: casadi gives the continuous matrices ``A(p), B(p), E(p)`` and their
parameter Jacobians once (small expressions), and the matrix functions come from the modal form.

Modal form. An RC network has ``A = C^-1 K`` with ``C`` the diagonal of node capacitances and
``K`` symmetric (a link conducts both ways alike), so ``S = C^1/2 A C^-1/2`` is symmetric:
``S = Q diag(lambda) Q^T`` with real ``lambda`` and orthonormal ``Q`` (``numpy.linalg.eigh``), and
``A = V diag(lambda) V^-1`` with ``V = C^-1/2 Q``, ``V^-1 = Q^T C^1/2``. For ``X = A dt``:

- ``exp(X) = V diag(e^x) V^-1``, ``phi1(X) = V diag(phi1(x)) V^-1``, ``phi2`` alike, with
  ``phi1(x) = (e^x - 1)/x`` and ``phi2(x) = (e^x - 1 - x)/x^2`` (``x = lambda dt``);
- their Frechet derivatives in a direction ``dX`` (Daleckii-Krein):
  ``L_f(X, dX) = V (F o (V^-1 dX V)) V^-1`` with ``F_ij = f[x_i, x_j]`` the divided difference
  (``f'`` where ``x_i`` and ``x_j`` nearly coincide).

Then ``Ad = exp(X)``, ``Bd = dt phi1 B``, ``E1 = dt phi2 E``, ``E0 = dt phi1 E - E1`` and their
derivatives follow by the product rule. The scalar functions use their Taylor series for
``|x| < 1`` (no cancellation) and the closed forms beyond.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from core.errors import EstimationError

_TERMS = 24  # Taylor terms for |x| < 1: the remainder is below 1/24! ~ 1.6e-24 relative


_FACT = np.cumprod([1.0, *range(1, _TERMS + 4)])  # 0! .. (_TERMS + 3)!


def _series(x: np.ndarray, offset: int, order: int = 0) -> np.ndarray:
    """``d^order/dx^order sum_k x^k/(k+offset)!`` for ``|x| < 1`` (Horner's scheme)."""
    ks = np.arange(order, _TERMS)
    coef = 1.0 / _FACT[ks + offset]
    if order:
        coef = coef * ks
    out = np.full_like(x, coef[-1])
    for c in coef[-2::-1]:
        out = out * x + c
    return out


def scalar_phis(x: np.ndarray, values: bool = True, derivatives: bool = True):
    """``([e^x, phi1, phi2], [their derivatives])`` elementwise, accurate for every real ``x``
    (either list is None when not asked for)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1.0
    xs = np.where(small, x, 0.5)  # placeholders keep both branches finite
    xl = np.where(small, 2.0, x)
    ex = np.exp(x)
    em1 = np.expm1(xl)
    vals = ders = None
    if values:
        p1 = np.where(small, _series(xs, 1), em1 / xl)
        p2 = np.where(small, _series(xs, 2), (em1 - xl) / xl**2)
        vals = [ex, p1, p2]
    if derivatives:
        d1 = np.where(small, _series(xs, 1, 1), (np.exp(xl) - em1 / xl) / xl)
        d2 = np.where(small, _series(xs, 2, 1), (em1 / xl - 2.0 * (em1 - xl) / xl**2) / xl)
        ders = [ex, d1, d2]
    return vals, ders


def divided_differences(x: np.ndarray) -> list[np.ndarray]:
    """``[F_exp, F_phi1, F_phi2]``: matrices ``F_ij = f[x_i, x_j]`` (``f'`` on the diagonal and
    wherever ``|x_i - x_j| <= 1e-5 max(1, |x_i|, |x_j|)``: there the midpoint derivative errs by
    ``(x_i - x_j)^2 |f'''| / 24``, below 1e-11, while the direct quotient would lose digits)."""
    xi, xj = x[:, None], x[None, :]
    diff = xi - xj
    close = np.abs(diff) <= 1e-5 * np.maximum(1.0, np.maximum(np.abs(xi), np.abs(xj)))
    vals, _ = scalar_phis(x, derivatives=False)
    ii, jj = np.nonzero(close)
    _, mids = scalar_phis(0.5 * (x[ii] + x[jj]), values=False)
    safe = np.where(close, 1.0, diff)
    out = []
    for v, mid in zip(vals, mids, strict=True):
        F = (v[:, None] - v[None, :]) / safe
        F[ii, jj] = mid
        out.append(F)
    return out


class Linearization:
    """Continuous matrices ``A B E`` and output rows ``C D F`` of the fitted outputs, with their
    derivatives wrt the parameters ``free_idx`` (casadi, evaluated numerically)."""

    def __init__(self, model, free_idx, outputs) -> None:
        s = model._sym
        zero = [ca.DM.zeros(s["x"].shape), ca.DM.zeros(s["u"].shape), ca.DM.zeros(s["d"].shape)]
        out_idx = [model.outputs.index(o) for o in outputs]
        ysel = s["y"][out_idx]
        mats = [ca.jacobian(s["xdot"], v) for v in (s["x"], s["u"], s["d"])]
        mats += [ca.jacobian(ysel, v) for v in (s["x"], s["u"], s["d"])]
        mats = ca.substitute(mats, [s["x"], s["u"], s["d"]], zero)
        pf = s["p"][list(free_idx)]
        jacs = [ca.jacobian(ca.vec(m), pf) for m in mats]
        self.shapes = [m.shape for m in mats]
        self.fn = ca.Function("linearization", [s["p"]], mats + jacs)
        self.nz = len(free_idx)
        self.free_idx = list(free_idx)
        names = list(model.parameters.index)
        self.cap_idx = [names.index(n.capacitance) for n in model.network.nodes]
        self.n_states = len(model.states)
        # scatter plans: casadi returns sparse matrices; only their nonzeros are copied
        self._mat_nz = [m.sparsity().get_triplet() for m in mats]
        self._jac_nz = []
        for jac, (rows, _) in zip(jacs, self.shapes, strict=True):
            vec_i, par_j = jac.sparsity().get_triplet()
            vec_i = np.asarray(vec_i, dtype=int)
            self._jac_nz.append((np.asarray(par_j, dtype=int), vec_i % rows, vec_i // rows))

    def caps(self, p: np.ndarray) -> np.ndarray:
        """Node capacitances for :func:`modal`; ones for a model with no network nodes (a
        Modelica model: ``modal`` then checks ``A`` itself for symmetry, else uses ``eig``)."""
        return p[self.cap_idx] if self.cap_idx else np.ones(self.n_states)

    def __call__(self, p: np.ndarray, derivatives: bool = True):
        """``(mats, dmats)``: six matrices and, per matrix, ``(nz, rows, cols)`` derivatives
        wrt ``log p_free`` (i.e. ``p_j dM/dp_j``)."""
        out = self.fn(p)
        mats = []
        for m, (r, c), shape in zip(out[:6], self._mat_nz, self.shapes, strict=True):
            dense = np.zeros(shape)
            dense[r, c] = np.asarray(m.nonzeros(), dtype=float)
            mats.append(dense)
        if not derivatives:
            return mats, None
        pf = np.asarray(p, dtype=float)[self.free_idx]
        dmats = []
        for jm, (j, r, c), shape in zip(out[6:], self._jac_nz, self.shapes, strict=True):
            dense = np.zeros((self.nz, *shape))
            dense[j, r, c] = np.asarray(jm.nonzeros(), dtype=float) * pf[j]
            dmats.append(dense)
        return mats, dmats


def modal(A: np.ndarray, caps: np.ndarray):
    """``(lam, V, Vinv)`` with ``A = V diag(lam) Vinv`` and real ``lam``, via the symmetric
    ``C^1/2 A C^-1/2``; a network that is not of that form goes through ``numpy.linalg.eig``."""
    sq = np.sqrt(caps)
    S = sq[:, None] * A / sq[None, :]
    if np.abs(S - S.T).max() <= 1e-9 * max(np.abs(S).max(), 1e-300):
        lam, Q = np.linalg.eigh(0.5 * (S + S.T))
        return lam, Q / sq[:, None], Q.T * sq[None, :]
    lam, V = np.linalg.eig(A)
    if np.max(np.abs(lam.imag)) > 1e-9 * max(np.max(np.abs(lam)), 1e-300):
        raise EstimationError(
            "the model's dynamics matrix has complex eigenvalues, which no RC network has; "
            "check the network's links and capacitances"
        )
    V = V.real
    return lam.real, V, np.linalg.inv(V)


def foh_with_derivatives(mats, dmats, caps: np.ndarray, dt: float):
    """``(Ad, Bd, E0, E1)`` and, if ``dmats`` is given, their ``(nz, ...)`` derivatives."""
    A, B, E = mats[:3]
    lam, V, Vi = modal(A, caps)
    x = lam * dt
    (ex, p1, p2), _ = scalar_phis(x, derivatives=False)
    Ad = (V * ex) @ Vi
    P1 = (V * p1) @ Vi
    P2 = (V * p2) @ Vi
    Bd = dt * P1 @ B
    E1 = dt * P2 @ E
    E0 = dt * P1 @ E - E1
    if dmats is None:
        return (Ad, Bd, E0, E1), None
    dA, dB, dE = dmats[:3]
    W = Vi @ (dA * dt) @ V  # (nz, n, n) in modal coordinates
    F0, F1, F2 = divided_differences(x)
    dAd = V @ (W * F0) @ Vi
    dP1 = V @ (W * F1) @ Vi
    dP2 = V @ (W * F2) @ Vi
    dBd = dt * (dP1 @ B + P1 @ dB)
    dE1 = dt * (dP2 @ E + P2 @ dE)
    dE0 = dt * (dP1 @ E + P1 @ dE) - dE1
    return (Ad, Bd, E0, E1), (dAd, dBd, dE0, dE1)
