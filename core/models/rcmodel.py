"""The RC model type shared by estimation, optimisation and the closed loop; and ``simulate``.

Conventions (see also :mod:`core.models.network`)
-------------------------------------------------
- ``x``: node temperatures [K] in ``.states`` order; ``u``: controls in ``.controls`` order
  (``conHea_<z>`` 0..1 [1] or ``QHea_<z>`` [W]); ``d``: disturbances in ``.disturbances`` order
  (glossary names, base units); ``p``: every parameter of the table in table order (base units).
- ``.f(x, u, d, p) -> xdot`` [K/s]; ``.h(x, u, d, p) -> y`` in ``.outputs`` order: zone air
  temperatures ``TZon_<z>`` [K], electric powers ``PHea_<z>`` [W], then ``PTot`` [W].
- The model is linear in (x, u, d) for fixed p: ``xdot = A x + B u + E d``, ``y = C x + D u + F d``;
  a heat pump's electric power (:attr:`RCModel.power_curves`) is its row times the known
  factor ``1 / COP(T_out(t))`` (:func:`core.models.plants.electric_outputs`), applied by
  :func:`simulate`, the plant model and the MPC.
- Between samples, controls ``u`` are held (zero-order hold: the value at ``t_k`` holds over
  ``[t_k, t_k+1)``) and exogenous inputs ``d`` (weather, gains) are piecewise linear (first-order
  hold: linear from ``d(t_k)`` to ``d(t_k+1)``). :meth:`RCModel.discretize_foh` is the exact
  discretisation of that; simulation, estimation, validation, the Kalman filter and the plant
  model all use it. With ``d`` constant over a step it equals the zero-order hold.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import pandas as pd
from scipy.linalg import expm

from core.errors import DataError, ModelError
from core.models.network import Network, build_symbolic
from core.models.plants import electric_outputs
from core.models.series import finite_values

PARAMETER_COLUMNS = ("Free", "Value", "Minimum", "Maximum", "Covariance", "Unit")


def parameter_table(rows: list[tuple]) -> pd.DataFrame:
    """A parameter table from rows ``(Name, Free, Value, Minimum, Maximum, Unit)``.

    The table is MPCPy's format (``Name,Free,Value,Minimum,Maximum,Covariance,Unit``), indexed by
    ``Name``, values in base units; ``Covariance`` starts as NaN (filled by estimation).
    """
    frame = pd.DataFrame(
        [
            {
                "Name": r[0],
                "Free": bool(r[1]),
                "Value": float(r[2]),
                "Minimum": float(r[3]),
                "Maximum": float(r[4]),
                "Covariance": np.nan,
                "Unit": str(r[5]),
            }
            for r in rows
        ]
    )
    return frame.set_index("Name")


def _check_table(table: pd.DataFrame) -> pd.DataFrame:
    missing = [c for c in PARAMETER_COLUMNS if c not in table.columns]
    if missing:
        raise ModelError(
            f"parameter table lacks columns {missing}; expected {list(PARAMETER_COLUMNS)}"
        )
    table = table.loc[:, list(PARAMETER_COLUMNS)].copy()
    table.index.name = "Name"
    if table.index.has_duplicates:
        dup = table.index[table.index.duplicated()].tolist()
        raise ModelError(f"parameter table has duplicate names {dup}")
    table["Free"] = table["Free"].astype(bool)
    for c in ("Value", "Minimum", "Maximum", "Covariance"):
        table[c] = table[c].astype(float)
    bad = table.index[~np.isfinite(table["Value"])].tolist()
    if bad:
        raise ModelError(f"parameters {bad} have no finite value")
    free = table[table["Free"]]
    out = free.index[(free["Value"] < free["Minimum"]) | (free["Value"] > free["Maximum"])]
    if len(out):
        name = out[0]
        raise ModelError(
            f"parameter '{name}' = {table.at[name, 'Value']:g} lies outside its bounds "
            f"[{table.at[name, 'Minimum']:g}, {table.at[name, 'Maximum']:g}]"
        )
    return table


@dataclass(frozen=True, eq=False)
class RCModel:
    """A linear RC model as casadi functions, with its parameter table.

    network: the declarative network; parameters: the table (indexed by ``Name``, columns
    ``Free Value Minimum Maximum Covariance Unit``, base units); descriptions: parameter name ->
    plain-language description; template: name of the template that made it (or ``""``).
    """

    network: Network
    parameters: pd.DataFrame
    descriptions: Mapping[str, str] = field(default_factory=dict)
    template: str = ""
    _sym: dict = field(init=False, repr=False)

    def __post_init__(self) -> None:
        table = _check_table(self.parameters)
        object.__setattr__(self, "parameters", table)
        sym = build_symbolic(self.network, tuple(table.index))
        object.__setattr__(self, "_sym", sym)
        args = [sym["x"], sym["u"], sym["d"], sym["p"]]
        names = ["x", "u", "d", "p"]
        object.__setattr__(self, "f", ca.Function("f", args, [sym["xdot"]], names, ["xdot"]))
        object.__setattr__(self, "h", ca.Function("h", args, [sym["y"]], names, ["y"]))

    # names -------------------------------------------------------------------------------------
    @property
    def states(self) -> tuple[str, ...]:
        return self._sym["states"]

    @property
    def controls(self) -> tuple[str, ...]:
        return self._sym["controls"]

    @property
    def disturbances(self) -> tuple[str, ...]:
        return self._sym["disturbances"]

    @property
    def outputs(self) -> tuple[str, ...]:
        return self._sym["outputs"]

    @property
    def power_outputs(self) -> tuple[str, ...]:
        """Names of the electric power outputs [W] (``PHea_<z>`` ..., ``PTot``)."""
        return self._sym["power_outputs"]

    @property
    def power_curves(self) -> dict:
        """``{power output: (COPCurve, zone)}``: the heat-pump powers, whose electric power is
        the linear row (the thermal power) times ``1 / COP(t)``
        (:func:`core.models.plants.electric_outputs`)."""
        return self.network.power_curves

    @property
    def zones(self) -> tuple[str, ...]:
        return tuple(s.removeprefix("TZon_") for s in self.states if s.startswith("TZon_"))

    @property
    def control_bounds(self) -> dict[str, tuple[float, float]]:
        """``{control: (lo, hi)}`` in base units."""
        return dict(self.network.controls)

    @property
    def p(self) -> np.ndarray:
        """Parameter values in table order [base units]."""
        return self.parameters["Value"].to_numpy(dtype=float)

    @property
    def free_parameters(self) -> tuple[str, ...]:
        return tuple(self.parameters.index[self.parameters["Free"]])

    # derived models ----------------------------------------------------------------------------
    def with_parameters(self, values: Mapping[str, float]) -> RCModel:
        """A copy with some parameter values replaced ``{name: value}`` [base units]."""
        table = self.parameters.copy()
        unknown = [k for k in values if k not in table.index]
        if unknown:
            raise ModelError(f"unknown parameters {unknown}; the model has {list(table.index)}")
        for k, v in values.items():
            table.at[k, "Value"] = float(v)
        return dataclasses.replace(self, parameters=table)

    def with_table(self, table: pd.DataFrame) -> RCModel:
        """A copy with a whole new parameter table (same names)."""
        missing = [k for k in self.parameters.index if k not in table.index]
        if missing:
            raise ModelError(f"parameter table lacks {missing}")
        return dataclasses.replace(self, parameters=table.loc[self.parameters.index])

    def _p(self, p) -> np.ndarray:
        if p is None:
            return self.p
        if isinstance(p, Mapping):
            return self.with_parameters(p).p
        arr = np.asarray(p, dtype=float).ravel()
        if arr.size != len(self.parameters):
            raise ModelError(f"expected {len(self.parameters)} parameter values, got {arr.size}")
        return arr

    def linear(self, p=None) -> tuple[np.ndarray, ...]:
        """``(A, B, E, C, D, F)`` with ``xdot = A x + B u + E d`` [K/s], ``y = C x + D u + F d``."""
        pv = self._p(p)
        s = self._sym
        jac = ca.Function(
            "lin",
            [s["p"]],
            [ca.jacobian(s["xdot"], v) for v in (s["x"], s["u"], s["d"])]
            + [ca.jacobian(s["y"], v) for v in (s["x"], s["u"], s["d"])],
        )
        out = jac(pv)
        return tuple(np.array(ca.DM(m).full(), dtype=float) for m in out)

    def discretize(self, dt: float, p=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact zero-order-hold discretisation over ``dt`` [s]: ``x+ = Ad x + Bd u + Ed d``."""
        Ad, Bd, E0, E1 = self.discretize_foh(dt, p)
        return Ad, Bd, E0 + E1

    def discretize_foh(
        self, dt: float, p=None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Exact discretisation over ``dt`` [s] with ``u`` held and ``d`` linear in time.

        ``x[k+1] = Ad x[k] + Bd u[k] + E0 d[k] + E1 d[k+1]``: ``u[k]`` holds over the step,
        ``d`` goes linearly from ``d[k]`` to ``d[k+1]`` (first-order hold). From one augmented
        matrix exponential (see :func:`phi_functions`): ``Ad = exp(A dt)``, ``Bd = dt phi1 B``,
        ``E1 = dt phi2 E``, ``E0 = dt phi1 E - E1``. ``E0 + E1`` is the zero-order-hold ``Ed``.
        """
        A, B, E, *_ = self.linear(p)
        return foh_matrices(A, B, E, float(dt))

    def step_function(self, dt: float, n_sub: int = 4) -> ca.Function:
        """RK4 with ``n_sub`` sub-steps over ``dt`` [s]: ``F(x, u, d, p) -> x_next`` (SX-based).

        The local error per sub-step is O(h^5) with ``h = dt / n_sub``; for the slowest-to-fastest
        time constant ``tau_min`` of the model it is below ``(h / tau_min)^5 / 120`` relative, and
        the method is stable for ``h < 2.78 tau_min``. Use :func:`rk4_substeps` to choose ``n_sub``.
        """
        s = self._sym
        x, u, d, p = s["x"], s["u"], s["d"], s["p"]
        h = float(dt) / int(n_sub)
        xk = x
        for _ in range(int(n_sub)):
            k1 = self.f(xk, u, d, p)
            k2 = self.f(xk + h / 2 * k1, u, d, p)
            k3 = self.f(xk + h / 2 * k2, u, d, p)
            k4 = self.f(xk + h * k3, u, d, p)
            xk = xk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return ca.Function("F", [x, u, d, p], [xk], ["x", "u", "d", "p"], ["x_next"])

    def time_constants(self, p=None) -> np.ndarray:
        """Time constants ``-1/Re(eig(A))`` [s], ascending."""
        A = self.linear(p)[0]
        ev = np.linalg.eigvals(A).real
        with np.errstate(divide="ignore"):
            return np.sort(-1.0 / ev)

    def describe(self) -> pd.DataFrame:
        """The parameter table with a ``Description`` column (for the wizard)."""
        out = self.parameters.copy()
        out["Description"] = [self.descriptions.get(n, "") for n in out.index]
        return out



def rk4_substeps(model: RCModel, dt: float, p=None, accuracy: float = 0.2) -> int:
    """Number of RK4 sub-steps so that ``h = dt/n <= accuracy * tau_min`` (relative error per
    sub-step below ``accuracy^5/120``, 2.7e-6 for the default 0.2)."""
    tau = model.time_constants(p)
    tau = tau[np.isfinite(tau) & (tau > 0)]
    if tau.size == 0:
        return 1
    return max(1, int(np.ceil(float(dt) / (accuracy * tau[0]))))


def phi_functions(A: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(exp(X), phi1(X), phi2(X))`` for ``X = A dt``, with ``phi1(X) = sum X^k/(k+1)!`` and
    ``phi2(X) = sum X^k/(k+2)!``: the blocks of the exponential of the augmented matrix
    ``[[X, I, 0], [0, 0, I], [0, 0, 0]]`` (one ``scipy.linalg.expm`` of size 3n)."""
    n = A.shape[0]
    M = np.zeros((3 * n, 3 * n))
    M[:n, :n] = A * dt
    M[:n, n : 2 * n] = np.eye(n)
    M[n : 2 * n, 2 * n :] = np.eye(n)
    eM = expm(M)
    return eM[:n, :n], eM[:n, n : 2 * n], eM[:n, 2 * n :]


def foh_matrices(A: np.ndarray, B: np.ndarray, E: np.ndarray, dt: float):
    """``(Ad, Bd, E0, E1)`` of :meth:`RCModel.discretize_foh` from the continuous matrices."""
    Ad, P1, P2 = phi_functions(A, dt)
    Bd = dt * (P1 @ B)
    E1 = dt * (P2 @ E)
    E0 = dt * (P1 @ E) - E1
    return Ad, Bd, E0, E1


# data helpers ----------------------------------------------------------------------------------
def _columns(frame: pd.DataFrame | None, names: tuple[str, ...], what: str) -> np.ndarray:
    """Columns ``names`` of ``frame`` as a finite float array (:func:`series.finite_values`)."""
    return finite_values(frame, names, what)


def signals(model: RCModel, exogenous: pd.DataFrame, controls: pd.DataFrame | None = None):
    """``(U, D)`` arrays on ``exogenous.index``: controls from ``controls`` (reindexed with a
    zero-order hold) or, if None, from ``exogenous``; disturbances from ``exogenous``."""
    index = exogenous.index
    if controls is None:
        cframe = exogenous
    else:
        cframe = (
            controls.reindex(index, method="ffill")
            if not controls.index.equals(index)
            else controls
        )
    U = _columns(cframe, model.controls, "controls")
    D = _columns(exogenous, model.disturbances, "exogenous data")
    return U, D


def initial_state(model: RCModel, x0) -> np.ndarray:
    """``x0`` as an array: a mapping ``{state: K}``, a sequence in state order, or one float."""
    n = len(model.states)
    if isinstance(x0, Mapping):
        missing = [s for s in model.states if s not in x0]
        if missing:
            raise ModelError(
                f"initial state lacks {missing}; the model's states are {model.states}"
            )
        return np.array([float(x0[s]) for s in model.states])
    arr = np.asarray(x0, dtype=float).ravel()
    if arr.size == 1:
        return np.full(n, float(arr[0]))
    if arr.size != n:
        raise ModelError(f"initial state has {arr.size} values; expected {n} ({model.states})")
    return arr


def _step_seconds(index: pd.DatetimeIndex) -> np.ndarray:
    if not isinstance(index, pd.DatetimeIndex):
        raise DataError(
            "time series must have a DatetimeIndex",
            expected="DatetimeIndex",
            found=type(index).__name__,
        )
    if not index.is_monotonic_increasing or index.has_duplicates:
        raise DataError("time index must be strictly increasing", found="unsorted or duplicates")
    return np.asarray((index[1:] - index[:-1]).total_seconds(), dtype=float)


def propagate(Ad: np.ndarray, G: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """States ``X`` (N+1, nx) of ``x[k+1] = Ad x[k] + G[k]`` from ``x0`` (``G``: (N, nx))."""
    X = np.empty((len(G) + 1, len(x0)))
    X[0] = x0
    AdT = Ad.T
    for k in range(len(G)):
        X[k + 1] = X[k] @ AdT + G[k]
    return X


def simulate_arrays(model: RCModel, dts: np.ndarray, U, D, x0, p=None):
    """Exact simulation over steps ``dts`` [s] (N of them) with inputs ``U``, ``D`` at the N+1
    times (controls held over each step, disturbances linear between samples):
    states ``X`` (N+1, nx) and outputs ``Y`` (N+1, ny)."""
    pv = model._p(p)
    A, B, E, C, Dm, F = model.linear(pv)
    dts = np.asarray(dts, dtype=float)
    U, D = np.asarray(U, dtype=float), np.asarray(D, dtype=float)
    G = np.empty((len(dts), A.shape[0]))
    keys = np.round(dts, 6)
    mats = {key: foh_matrices(A, B, E, float(key)) for key in np.unique(keys)}
    for key, (_, Bd, E0, E1) in mats.items():
        rows = np.flatnonzero(keys == key)
        G[rows] = U[rows] @ Bd.T + D[rows] @ E0.T + D[rows + 1] @ E1.T
    x0 = np.asarray(x0, dtype=float)
    if len(mats) <= 1:
        Ad = next(iter(mats.values()))[0] if mats else np.eye(A.shape[0])
        X = propagate(Ad, G, x0)
    else:
        X = np.empty((len(dts) + 1, A.shape[0]))
        X[0] = x0
        for k, key in enumerate(keys):
            X[k + 1] = mats[key][0] @ X[k] + G[k]
    Y = electric_outputs(model, X @ C.T + U @ Dm.T + D @ F.T, D, X)
    return X, Y


def simulate(
    model: RCModel,
    exogenous: pd.DataFrame,
    controls: pd.DataFrame | None,
    x0,
    p=None,
) -> pd.DataFrame:
    """Simulate ``model`` on the index of ``exogenous`` (exact discretisation: controls held,
    disturbances linear between samples).

    exogenous: disturbances (glossary names, base units) on a UTC DatetimeIndex; controls: the
    control signals (reindexed onto that index with a zero-order hold), or None to take them from
    ``exogenous``; x0: initial state at the first time [K] (mapping, array or one float);
    p: parameter values (None: the table's, a mapping, or an array in table order).
    Returns a DataFrame with the states then the outputs at each time of the index (the outputs
    at ``t_k`` use ``x(t_k)``, the controls held from ``t_k`` and the disturbances at ``t_k``).
    Exact for held controls and disturbances linear between the samples (first-order hold): no
    discretisation error beyond floating point.
    """
    if getattr(model, "path", "lp") == "nlp":  # a nonlinear Modelica model: RK4
        from core.models.nonlinear import simulate_nonlinear

        return simulate_nonlinear(model, exogenous, controls, x0, p)
    dts = _step_seconds(exogenous.index)
    U, D = signals(model, exogenous, controls)
    X, Y = simulate_arrays(model, dts, U, D, initial_state(model, x0), p)
    return simulation_frame(model, exogenous.index, X, Y)


def simulation_frame(model, index: pd.DatetimeIndex, X: np.ndarray, Y: np.ndarray) -> pd.DataFrame:
    """States ``X`` then the outputs ``Y`` that are not states, on ``index`` (a simulation's
    result frame)."""
    out = pd.DataFrame(X, index=index, columns=list(model.states))
    for i, name in enumerate(model.outputs):
        if name not in out.columns:
            out[name] = Y[:, i]
    return out
