"""What a fit can and cannot tell: parameter variances, bound hits, unidentifiable or poorly
identifiable parameters, each with advice on the measured data that would pin them down."""

from __future__ import annotations

import numpy as np


def diagnose(model, free_idx, z, lbz, ubz, J, resid, nobs) -> tuple[np.ndarray, list[str]]:
    """Variances of the free parameters [unit^2] and warnings (bounds, identifiability) with
    advice for measured data."""
    names = [model.parameters.index[i] for i in free_idx]
    notes: list[str] = []
    nf = len(free_idx)
    at_lo = z - lbz < 1e-3
    at_hi = ubz - z < 1e-3
    for j, name in enumerate(names):
        if at_lo[j] or at_hi[j]:
            which = "lower" if at_lo[j] else "upper"
            notes.append(
                f"parameter '{name}' hit its {which} bound; widen the bound if it is physical, "
                f"else fix it. {_advice(name)}"
            )
    var_p = np.full(nf, np.nan)
    active = ~(at_lo | at_hi)
    cols = np.concatenate([active, np.ones(J.shape[1] - nf, dtype=bool)])
    Ja = J[:, cols]
    dof = max(nobs - Ja.shape[1], 1)
    sigma2 = float(resid @ resid) / dof
    # the singular values of J are those of its triangular factor (QR first: J is tall)
    _, sv, Vt = np.linalg.svd(np.linalg.qr(Ja, mode="r"), full_matrices=False)
    if sv.size and sv[-1] <= 1e-10 * sv[0]:
        weak = np.argsort(-np.abs(Vt[-1]))[:3]
        act_names = [n for n, a in zip(names, active, strict=True) if a]
        labels = [act_names[i] if i < len(act_names) else f"x0[{i - len(act_names)}]" for i in weak]
        notes.append(
            "the data cannot tell these apart (unidentifiable): "
            + ", ".join(labels)
            + "; fix some of them at known values, or "
            + _advice(act_names[weak[0]] if weak[0] < len(act_names) else "")
        )
        return var_p, notes
    cov = (Vt.T / sv**2) @ Vt * sigma2
    rel = np.sqrt(np.clip(np.diag(cov)[: int(active.sum())], 0, None))  # std of log p
    p = np.asarray(model.p)[free_idx][active]
    var_p[active] = (rel * p) ** 2
    poor = [n for n, r in zip(np.array(names)[active], rel, strict=True) if r > 0.5]
    if poor and sigma2 > 0:
        notes.append(
            "poorly identifiable (relative standard error above 50 %): "
            + ", ".join(poor)
            + "; their values are guesses the data barely constrain. "
            + _advice(poor[0])
        )
    return var_p, notes


def _advice(name: str) -> str:
    """What measured data would pin parameter ``name`` down."""
    base = name.split("_", 1)[0]
    if base.startswith("aSol"):
        return (
            "Solar apertures need sunny days with the heating off or steady, and a measured "
            "irradiance on the facade (or global horizontal irradiance and the site)."
        )
    if base.startswith(("RExt", "R", "RWin")) and not base.startswith("RMas"):
        return (
            "Envelope resistances need days with a wide outdoor-indoor temperature difference "
            "(cold nights, several days) and the heater power metered."
        )
    if base.startswith(("CMas", "RMas", "CWal", "RWal")):
        return (
            "Mass and wall nodes need slow excitation: heater steps held for hours (a PRBS or a "
            "night set-back) over several days, or a free-floating weekend."
        )
    if base.startswith(("CAir", "C")):
        return (
            "Air capacities need fast excitation: heater steps of 10-60 minutes sampled every "
            "few minutes."
        )
    if base.startswith(("RInt", "RAdj")):
        return (
            "Links between zones need the zones heated differently (one on, the other off) "
            "and every zone's air temperature measured."
        )
    return (
        "Richer data help: several days, heater steps held for hours, a measured outdoor "
        "temperature and irradiance, and one air-temperature sensor per zone."
    )
