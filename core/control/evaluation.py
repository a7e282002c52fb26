"""What a study evaluates beyond its one MPC and baseline run: the savings-discomfort trade-off
(:mod:`core.control.tradeoff`) and the spread under forecast errors
(:mod:`core.control.uncertainty`).

:class:`Evaluation` holds the settings (a Scenario's ``control.evaluation``); :func:`evaluate`
runs them through two callables that run one closed loop each, so the plant, the period and the
problem stay the caller's (:func:`core.scenario.stages.evaluate` for a study).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from core.control import tradeoff as _tradeoff
from core.control import uncertainty as _uncertainty
from core.control.forecast import DEFAULT_TAU
from core.errors import DataError


@dataclass(frozen=True)
class Evaluation:
    """Settings of the extra closed loops of a study (all off by default)."""

    weights: tuple = ()
    """MPC comfort weights (prices of discomfort, in the study's ``comfort.soft_weight`` unit)
    for the trade-off curve; the study's own MPC run is one more point."""
    offsets: tuple = ()
    """Thermostat set-point offsets above the lower bound [K] for the baseline's curve (two or
    more; the study's own baseline run is one more point)."""
    seeds: int = 0
    """Number of forecast-error seeds (0: no uncertainty runs)."""
    load_error: float = 0.2
    """[1] forecast error of the internal gains at 24 h, relative to their mean."""
    weather_error: Mapping = field(default_factory=dict)
    """``{variable or pattern: std at 24 h}`` [base units] replacing the default weather errors
    (:data:`core.control.uncertainty.DEFAULT_NOISE`)."""
    tau: float = DEFAULT_TAU
    """[s] correlation time of the AR(1) forecast errors."""
    hedge: float = 0.0
    """[K] comfort margin at 24 h lead of the hedged runs (0: no hedged runs)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "weights", tuple(float(w) for w in self.weights))
        object.__setattr__(self, "offsets", tuple(float(o) for o in self.offsets))
        if any(not (np.isfinite(w) and w > 0) for w in self.weights):
            raise DataError(
                "a comfort weight must be positive",
                column="weights",
                expected="weights > 0",
                found=str(self.weights),
            )
        if not (isinstance(self.seeds, int) and self.seeds >= 0):
            raise DataError(
                "the number of seeds must be a whole number >= 0",
                column="seeds",
                expected="an integer >= 0",
                found=repr(self.seeds),
            )
        if not (self.hedge >= 0 and self.load_error >= 0 and self.tau > 0):
            raise DataError(
                "the hedge and the load error must be >= 0 and tau > 0",
                column="hedge",
                expected="hedge >= 0 [K], load_error >= 0 [1], tau > 0 [s]",
                found=f"hedge={self.hedge}, load_error={self.load_error}, tau={self.tau}",
            )

    @property
    def active(self) -> bool:
        return bool(self.weights or self.offsets or self.seeds)

    def hedges(self) -> tuple[float, ...]:
        return (0.0, self.hedge) if self.hedge > 0 else (0.0,)


def study_defaults(soft_weight: float | None, offset: float = 0.5, seeds: int = 5) -> dict:
    """A study's ``control.evaluation`` to start from: MPC at a tenth, a third and three times
    its comfort weight (none with hard bounds), the thermostat 0.5 K below to 1 K above its
    offset, ``seeds`` forecast-error seeds with and without a 0.3 K hedge."""
    weights = [] if not soft_weight else [soft_weight / 10, soft_weight / 3, soft_weight * 3]
    offsets = [max(offset - 0.5, 0.0), offset + 0.5, offset + 1.0]
    offsets = sorted({round(o, 6) for o in offsets if abs(o - offset) > 1e-9})
    return {"weights": weights, "offsets": offsets, "seeds": int(seeds), "hedge": 0.3}


def evaluate(
    settings: Evaluation,
    run_mpc: Callable[..., dict],
    run_baseline: Callable[[float], dict],
    progress: Callable[[float, str], None] | None = None,
) -> dict[str, dict]:
    """KPIs of each extra run, keyed by controller name (``mpc@<weight>``,
    ``baseline@<offset>``, ``mpc~s<seed>~h<hedge>``).

    run_mpc(weight=None, seed=None, hedge=0.0) -> KPI dict: one MPC closed loop (``weight``
    None: the study's; ``seed`` None: the study's own forecasts, else that seed's forecast
    errors); run_baseline(offset) -> KPI dict.
    """
    report = progress or (lambda f, m: None)
    jobs: list[tuple[str, Callable[[], dict]]] = []
    for w in settings.weights:
        jobs.append((_tradeoff.controller_name("mpc", w), lambda w=w: run_mpc(weight=w)))
    for o in settings.offsets:
        jobs.append((_tradeoff.controller_name("baseline", o), lambda o=o: run_baseline(o)))
    for h in settings.hedges() if settings.seeds else ():
        for s in range(settings.seeds):
            name = _uncertainty.controller_name(s, h)
            jobs.append((name, lambda s=s, h=h: run_mpc(seed=s, hedge=h)))
    out = {}
    for k, (name, job) in enumerate(jobs):
        report(k / len(jobs), f"evaluation run {k + 1} of {len(jobs)} ({name})")
        out[name] = job()
    report(1.0, "evaluation runs done")
    return out
