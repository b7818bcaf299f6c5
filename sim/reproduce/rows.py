"""The ten rows of the reproduction table, built from the per-seed measures.

Every row's ``value`` is a mean over seeds (or over all runs of all seeds, where stated)
and its ``spread`` the sample standard deviation (ddof = 1; 0 with a single seed) over the
seeds of the per-seed value. The criteria are those of :mod:`sim.reproduce.criteria`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from sim.reproduce import criteria as C
from sim.reproduce.criteria import ObservationRow
from sim.reproduce.insertion_measures import SETUPS

__all__ = ["insertion_rows", "pushing_rows", "seed_stats"]

KR = "Kramberger et al. 2016"
GU = "Girgin and Ugur"
SPREAD = "spread: sample std over {n} seeds"


def seed_stats(values: Sequence[float | None]) -> tuple[float | None, float | None]:
    """Mean and sample std (ddof=1; 0 for one value) of the finite values, or (None, None).

    Examples
    --------
    >>> from sim.reproduce.rows import seed_stats
    >>> mean, std = seed_stats([0.5, 0.7, None])  # None: a seed that gave no value
    >>> print(round(mean, 3), round(std, 3), seed_stats([None]))
    0.6 0.141 (None, None)
    """
    v = np.array([float(x) for x in values if x is not None and math.isfinite(float(x))])
    if v.size == 0:
        return None, None
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0


def _ms(stats: tuple[float | None, float | None]) -> dict[str, float | None]:
    return {"mean": stats[0], "std": stats[1]}


def _per_setup(seeds: list[dict], key: str, labels=tuple(SETUPS)) -> dict[str, dict]:
    return {lab: _ms(seed_stats([s["setups"][lab][key] for s in seeds])) for lab in labels}


def _worst(per: dict[str, dict], pick=max) -> tuple[float | None, float | None]:
    ok = {k: v for k, v in per.items() if v["mean"] is not None}
    if len(ok) < len(per) or not ok:
        return None, None
    lab = pick(ok, key=lambda k: ok[k]["mean"])
    return ok[lab]["mean"], ok[lab]["std"]


def insertion_rows(seeds: list[dict]) -> list[ObservationRow]:
    """K1-K5 from the outputs of :func:`sim.reproduce.insertion_measures.insertion_seed`."""
    n = len(seeds)
    sp = SPREAD.format(n=n)
    rows = []
    k1 = _per_setup(seeds, "k1")
    rows.append(
        ObservationRow(
            "K1",
            KR,
            "Figs. 7, 9",
            "the nearest forces differ from the generalized ones far more than the measured do",
            "per setup mean over held-out depths of RMS(measured force - generalized profile) / "
            "mean RMS(nearest profile - generalized profile), N/N, both on one axis: the "
            "samples of the generalized execution, each at its own phase s_i; value: the "
            f"largest setup mean over seeds; {sp}; details: the uniform-in-phase value and "
            "the insertion / landing split (landing: first sample within 1 mm of the bottom)",
            *_worst(k1),
            "<= 0.5 in all three setups",
            C.k1_reproduced({k: v["mean"] for k, v in k1.items()}),
            {"axis": "samples of the generalized execution", "per_setup": k1, **_split(seeds)},
        )
    )
    k2 = _per_setup(seeds, "k2")
    rows.append(
        ObservationRow(
            "K2",
            KR,
            "§IV, held-out demonstration",
            "the generalized profile predicts a new demonstration better than the nearest one",
            "per setup mean over held-out depths of the offline force RMSE (N) of the generalized "
            "/ of the nearest profile against a held-out demonstration; value: the largest "
            f"setup mean; {sp}",
            *_worst(k2),
            "<= 0.8 in all three setups",
            C.k2_reproduced({k: v["mean"] for k, v in k2.items()}),
            {"per_setup": k2, "precondition": _precondition(seeds)},
        )
    )
    k3 = _per_setup(seeds, "k3")
    lwr4 = {k: v for k, v in k3.items() if k.startswith("LWR-4")}
    rows.append(
        ObservationRow(
            "K3",
            KR,
            "Figs. 8, 10",
            "phase stopping is more frequent with the nearest forces",
            "per setup mean execution time (s) of complete executions (start to progress 1) "
            "with the nearest / with the generalized forces over the depths both completed, "
            "phase-stopping gain 0.03 1/N^2; value: the smaller LWR-4 setup mean (UR5 in "
            f"details); {sp}; details: the insertion / landing split",
            *_worst(lwr4, pick=min),
            ">= 1.1 in both LWR-4 setups",
            C.k3_reproduced({k: v["mean"] for k, v in lwr4.items()}),
            {"per_setup": k3, **_split(seeds)},
        )
    )
    rows.append(_k4(seeds, sp))
    rows.append(_k5(seeds, sp))
    return rows


def _precondition(seeds: list[dict]) -> dict[str, Any]:
    """K2's precondition per setup: met in every seed, the within / between spreads (means).

    Reported beside the verdict, never part of it (the criterion stays K2's).
    """
    out: dict[str, Any] = {}
    for lab in SETUPS:
        per = [s["setups"][lab].get("precondition") for s in seeds]
        per = [p for p in per if p]
        if not per:
            continue
        out[lab] = {
            "met": all(p["met"] for p in per),
            "met_in_seeds": sum(bool(p["met"]) for p in per),
            "within_N": seed_stats([p["within_N"] for p in per])[0],
            "between_N": seed_stats([p["between_N"] for p in per])[0],
        }
    return out


def _split(seeds: list[dict]) -> dict[str, Any]:
    """Per setup, the insertion / landing split and the uniform-in-phase K1 (means over seeds)."""
    out: dict[str, Any] = {}
    for lab in SETUPS:
        per = [s["setups"][lab].get("split") for s in seeds]
        per = [p for p in per if p]
        if not per:
            continue
        entry: dict[str, Any] = {
            "k1_uniform_in_phase": _ms(seed_stats([p["k1_uniform_in_phase"] for p in per]))
        }
        for part in ("insertion", "landing"):
            entry[part] = {k: _ms(seed_stats([p[part][k] for p in per])) for k in per[0][part]}
        out[lab] = entry
    return {"split": out}


def _k4(seeds: list[dict], sp: str) -> ObservationRow:
    c = [s["setups"]["UR5 round"]["k4"] for s in seeds]
    n_near = sum(x["n_nearest"] for x in c)
    stops_near = sum(x["stops_nearest"] for x in c)
    stops_lwr = sum(x["stops_lwr"] for x in c)
    share = stops_near / n_near if n_near else None
    _, spread = seed_stats([x["stops_nearest"] / x["n_nearest"] for x in c if x["n_nearest"]])
    return ObservationRow(
        "K4",
        KR,
        "§IV, UR5",
        "the nearest forces stop the UR5 for safety reasons; the generalized ones complete",
        "share of the UR5 executions with the nearest forces ending in a protective stop, "
        f"all depths and seeds pooled; {sp} of the per-seed share",
        share,
        spread,
        ">= 0.5 of the nearest executions stopped, no generalized one",
        C.k4_reproduced(share, stops_lwr),
        {
            "stops_nearest": stops_near,
            "n_nearest": n_near,
            "stops_generalized": stops_lwr,
            "n_generalized": sum(x["n_lwr"] for x in c),
        },
    )


def _k5(seeds: list[dict], sp: str) -> ObservationRow:
    per, pairs = {}, {}
    for lab in SETUPS:
        f = seed_stats([s["setups"][lab]["k5"][0] for s in seeds])
        d = seed_stats([s["setups"][lab]["k5"][1] for s in seeds])
        per[lab] = {
            "rmse_last_over_first": _ms(f),
            "duration_last_over_first": _ms(d),
        }
        pairs[lab] = (f[0], d[0])
    cand = [
        (v[q]["mean"], v[q]["std"])
        for v in per.values()
        for q in ("rmse_last_over_first", "duration_last_over_first")
    ]
    value, spread = (None, None) if any(m is None for m, _ in cand) else max(cand)
    return ObservationRow(
        "K5",
        "Abu-Dakka et al. 2015 (Kramberger et al. 2016, §III-C)",
        "iterative learning",
        "iterative learning lowers force error and duration",
        "per setup force RMSE (N) and duration (s) at the last repetition / at the first, "
        "generalized skill at 13 cm; value: the largest of the six setup means; "
        f"{sp}",
        value,
        spread,
        "both < 1 (decrease) in all three setups",
        C.k5_reproduced(pairs),
        {"per_setup": per},
    )


def _runs(seeds: list[dict], cond: str) -> list[list[dict]]:
    return [[r for r in s["runs"] if r["condition"] == cond] for s in seeds]


def _mean_err(runs: list[dict]) -> float:
    return float(np.mean([r["final_error_m"] for r in runs])) if runs else math.nan


def pushing_rows(seeds: list[dict]) -> list[ObservationRow]:
    """G1-G5 from the outputs of :func:`sim.reproduce.pushing_measures.pushing_seed`."""
    sp = SPREAD.format(n=len(seeds))
    mnf, mwf = _runs(seeds, "Misplaced-No-Force"), _runs(seeds, "Misplaced-With-Force")
    dnf, dwf = _runs(seeds, "Default-No-Force"), _runs(seeds, "Default-With-Force")
    flat = [r for rs in mnf for r in rs]
    early = [
        [r["slip_fraction"] is not None and r["slip_fraction"] <= C.G1_EARLY_FRACTION for r in rs]
        for rs in mnf
    ]
    rows = [
        ObservationRow(
            "G1",
            GU,
            "Fig. 5, §III-F",
            "misplaced, no coupling: the box slips away early",
            "share of the misplaced runs without coupling whose box slips within the first half "
            "of the push (slip: contact lost > 0.2 s, or box centre > 4 cm from the gripper's "
            f"push line; all runs pooled); {sp} of the per-seed share",
            float(np.mean([e for es in early for e in es])) if flat else None,
            seed_stats([np.mean(e) for e in early if e])[1],
            ">= 2/3 of runs slip, within the first half of the push",
            C.g1_reproduced([r["slip_fraction"] for r in flat]),
            {
                "runs": len(flat),
                "slipped_any_time": sum(r["slip_s"] is not None for r in flat),
                "slip_fraction_mean": seed_stats([r["slip_fraction"] for r in flat])[0],
            },
        )
    ]
    ew, eo = _mean_err([r for rs in mwf for r in rs]), _mean_err(flat)
    rw = [r for rs in mwf for r in rs]
    rows.append(
        ObservationRow(
            "G2",
            GU,
            "Figs. 3, 5",
            "misplaced, with coupling (J^T): the box is kept and pushed toward the target",
            "mean final box position error with coupling / without (m/m), misplaced box, all "
            f"runs pooled; {sp} of the per-seed ratio",
            ew / eo if eo > 0 else None,
            seed_stats(
                [_mean_err(a) / _mean_err(b) for a, b in zip(mwf, mnf, strict=True) if a and b]
            )[1],
            "no slip, no protective stop, error < the no-coupling runs'",
            C.g2_reproduced(
                [r["slip_s"] is not None for r in rw], [r["stopped"] for r in rw], ew, eo
            ),
            {
                "error_with_cm": 100 * ew,
                "error_without_cm": 100 * eo,
                "slips_with": sum(r["slip_s"] is not None for r in rw),
                "stops_with": sum(r["stopped"] for r in rw),
                "runs": len(rw),
            },
        )
    )
    rows += _g3_g5(seeds, dnf, dwf, mnf, mwf, sp)
    return rows


def _g3_g5(seeds, dnf, dwf, mnf, mwf, sp) -> list[ObservationRow]:
    ew = _mean_err([r for rs in dwf for r in rs])
    eo = _mean_err([r for rs in dnf for r in rs])
    diffs = [_mean_err(a) - _mean_err(b) for a, b in zip(dwf, dnf, strict=True) if a and b]
    out = [
        ObservationRow(
            "G3",
            GU,
            "Fig. 5",
            "default box: both controllers reach the target",
            "mean final box position error with coupling - without (cm), default box, all runs "
            f"pooled; {sp} of the per-seed difference",
            100 * (ew - eo),
            100 * seed_stats(diffs)[1] if diffs else None,
            "both mean final errors <= 1 cm, and with <= without + 1 cm",
            C.g3_reproduced(ew, eo),
            {"error_with_cm": 100 * ew, "error_without_cm": 100 * eo},
        )
    ]
    on = [[r["onset_fraction"] for r in rs] for rs in mwf]
    flat = [f for fs in on for f in fs]
    found = [f for f in flat if f is not None]
    default_onsets = [r["onset_s"] is not None for rs in dnf + dwf for r in rs]
    false_on = sum(default_onsets)
    out.append(
        ObservationRow(
            "G4",
            GU,
            "Fig. 3",
            "the force leaves the prediction when the misplaced box is met",
            "onset t / tau, misplaced with coupling: first time after the first contact from "
            "which |F - F_des| > 2 predicted std (HMM-GMR) in Fx or Fy for >= 0.1 s; mean over "
            f"runs; {sp} of the per-seed mean",
            float(np.mean(found)) if found else None,
            seed_stats(
                [
                    np.mean([f for f in fs if f is not None])
                    for fs in on
                    if any(f is not None for f in fs)
                ]
            )[1],
            "an onset in every misplaced run, each <= 0.6 of the push, and no onset in >= 2/3 "
            "of the default-box runs",
            C.g4_reproduced(flat, default_onsets),
            {
                "onsets_found": len(found),
                "runs": len(flat),
                "onset_no_coupling_mean": seed_stats(
                    [r["onset_fraction"] for rs in mnf for r in rs]
                )[0],
                "contact_fraction_mean": seed_stats(
                    [r["contact_s"] / r["tau_s"] for rs in mwf for r in rs if r["contact_s"]]
                )[0],
                "onsets_in_default_runs": false_on,
                "latest_onset_fraction": max(found) if found else None,
                "default_runs": sum(len(rs) for rs in dnf + dwf),
            },
        )
    )
    labels = seeds[0]["generalization"] if seeds else ()
    g = {k: seed_stats([s["generalization"][k] for s in seeds]) for k in labels}
    if not seeds:
        out.append(
            ObservationRow(
                "G5", GU, "Fig. 6, §III-G", "no seed completed", "", None, None, "", False
            )
        )
        return out
    ip, a, b = (g[k][0] for k in ("interpolated GMR (A,B -> C)", "model A alone", "model B alone"))
    ratios = [
        s["generalization"]["interpolated GMR (A,B -> C)"]
        / min(s["generalization"]["model A alone"], s["generalization"]["model B alone"])
        for s in seeds
    ]
    out.append(
        ObservationRow(
            "G5",
            GU,
            "Fig. 6, §III-G",
            "the interpolated model at C is close to what is measured at C",
            "force RMSE (Fx, Fy; N) at C of the interpolated GMR (A, B -> C) / of the better "
            f"single model (A or B alone), means over seeds; {sp} of the per-seed ratio",
            ip / min(a, b),
            seed_stats(ratios)[1],
            "interpolated RMSE below both the A-only and the B-only model",
            C.g5_reproduced(ip, a, b),
            {"models": {k: {"mean_N": m, "std_N": s} for k, (m, s) in g.items()}},
        )
    )
    return out
