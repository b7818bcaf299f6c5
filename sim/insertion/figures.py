"""Figures of the peg-in-hole experiment in the style of Kramberger et al. 2016, Figs. 3-10.

One colour per method in every figure (:data:`COLORS`: the LWR-generalized reference blue,
the nearest demonstration red, ...); a method's reference is dashed and drawn on top, what
was measured while tracking it solid in the same colour, raw and pale with the display
low-pass over it (:data:`~sim.insertion.figure_style.DISPLAY_FILTER`; RMSEs on the figures
are of the raw signal); library recordings are grey, deeper = darker, labelled by depth;
black dashed lines are the ideal (no phase stopping) or a labelled threshold.

- ``fig3_positions_*``: library positions and the generalized trajectory (blue) at the
  figure depth (13 cm), x and y in mm from the generalized trajectory's start, z in mm;
- ``fig4_quaternions_*``: the orientation quaternion ``q`` as its rotation vector
  ``2 log q`` (mrad) and the rotation angle (mrad);
- ``fig5_forces_*`` / ``fig6_torques_*``: library forces / torques and the LWR-generalized
  profile (blue);
- ``fig7_execution_forces_*``: forces and torques during execution (Kramberger et al. 2016,
  Fig. 7): each method's reference (dashed) and the wrench measured while tracking it,
  the RMSE per channel in each panel;
- ``fig8_phase_*``: progress over time, ideal without phase stopping (black dashed) and actual
  per method (a note says so when the curves overlap);
- ``insertion_overview.png``: force RMSE and relative execution time per depth, method and
  condition (one execution each), and their mean ± std over the n depths;
- ``insertion_ilc.png``: iterative learning over repetitions, as the change from the first;
- ``insertion_schemes.png``: execution schemes side by side (when several ran).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.insertion.figure_style import (
    CH,
    COLORS,
    DISPLAY_FILTER,
    LABELS,
    UNITS,
    channel_rmse,
    depth_grey,
    measured_line,
    reference_line,
    save_figure,
)

__all__ = ["CH", "COLORS", "LABELS", "UNITS", "phase_panel", "save_figure", "write_all"]

#: when phase stopping moves the progress by less than this, the curves are said to overlap
OVERLAP = 0.05


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _tag(robot: str, peg: str) -> str:
    return f"{robot}_{peg}"


def _rotvec_mrad(q_wxyz) -> np.ndarray:
    """Rotation vectors ``2 log q`` (mrad) of unit quaternions given as (w, x, y, z)."""
    from scipy.spatial.transform import Rotation

    q = np.asarray(q_wxyz, dtype=np.float64)
    return 1e3 * Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_rotvec()


def _orientation(q_wxyz) -> np.ndarray:
    """Columns: rotation angle, then the rotation vector's x, y, z (all mrad)."""
    r = _rotvec_mrad(q_wxyz)
    return np.column_stack([np.linalg.norm(r, axis=1), r])


def _ax_plot(ax, t, y, color: str, **kw):
    """``ax.plot(t, y, color=color, **kw)``: a signal drawn as it is."""
    return ax.plot(t, y, color=color, **kw)[0]


def _library_specs(pose_gen, w_gen, t_gen, t_w):
    """Return per library figure: name, y labels, getter, generalized curve, its time, note."""
    x0 = pose_gen[0, :2]

    def positions(p):
        return np.column_stack([1e3 * (p[:, :2] - x0), 1e3 * p[:, 2]])

    origin = f"x₀, y₀ = ({1e3 * x0[0]:.2f}, {1e3 * x0[1]:.2f}) mm, the generalized start"
    return [
        (
            "fig3_positions",
            ["x − x₀ (mm)", "y − y₀ (mm)", "z (mm)"],
            lambda d: positions(d.motion[:, :3]),
            positions(pose_gen[:, :3]),
            t_gen,
            f"positions; {origin}",
        ),
        (
            "fig4_quaternions",
            ["rotation angle (mrad)", "θx (mrad)", "θy (mrad)", "θz (mrad)"],
            lambda d: _orientation(d.motion[:, 3:7]),
            _orientation(pose_gen[:, 3:7]),
            t_gen,
            "orientation q as the rotation vector θ = 2 log q",
        ),
        (
            "fig5_forces",
            [f"{c} (N)" for c in CH[:3]],
            lambda d: d.wrench[:, :3],
            w_gen[:, :3],
            t_w,
            f"forces; recordings raw (pale) and through a {DISPLAY_FILTER}",
        ),
        (
            "fig6_torques",
            [f"{c} (N·m)" for c in CH[3:]],
            lambda d: d.wrench[:, 3:6],
            w_gen[:, 3:6],
            t_w,
            f"torques; recordings raw (pale) and through a {DISPLAY_FILTER}",
        ),
    ]


def _library_panels(out: Path, robot, peg, library, movement, lwr_model, h) -> list[Path]:
    plt = _plt()
    gen = movement.generalize([h])
    t_gen = gen.times_ * 1.0
    pose_gen = gen.rollout(t_gen)
    s_gen = np.linspace(0.0, 1.0, 400)
    w_gen = np.asarray(lwr_model.profile([h])(s_gen))
    depths = [float(d.params["depth"]) for d in library]
    order = np.argsort(depths)  # shallow to deep: the legend reads light to dark
    paths = []
    for name, labels, get, yg, tg, what in _library_specs(pose_gen, w_gen, t_gen, s_gen * gen.tau_):
        n = len(labels)
        fig, axes = plt.subplots(n, 1, figsize=(7, 1.9 * n + 0.9), sharex=True)
        for k in order:
            d = library[int(k)]
            y = get(d)
            for i, ax in enumerate(axes):
                draw = measured_line if name in ("fig5_forces", "fig6_torques") else _ax_plot
                draw(
                    ax,
                    d.t,
                    y[:, i],
                    depth_grey(depths[k], depths),
                    lw=0.9,
                    label=f"{100 * depths[k]:.0f} cm" if i == 0 else None,
                )
        for i, ax in enumerate(axes):
            ax.plot(
                tg,
                yg[:, i],
                color=COLORS["lwr"],
                lw=1.8,
                label=f"generalized (LWR), {100 * h:.0f} cm" if i == 0 else None,
            )
            ax.set_ylabel(labels[i])
            ax.ticklabel_format(axis="y", useOffset=False)
            ax.grid(alpha=0.3)
        axes[-1].set_xlabel("t (s)")
        fig.legend(
            *axes[0].get_legend_handles_labels(),
            fontsize=7,
            ncol=6,
            loc="lower center",
            title="library depth (darker = deeper)",
            title_fontsize=7,
        )
        fig.suptitle(f"{robot} {peg}: library and generalized\n{what}", fontsize=9)
        bottom = 0.45 / fig.get_figheight()
        path = out / f"{name}_{_tag(robot, peg)}.png"
        paths.append(save_figure(fig, path, rect=(0, bottom, 1, 1)))
    return paths


def execution_wrench(axes, results: dict) -> None:
    """Draw each method's reference (dashed, on top) and the wrench measured while tracking it.

    The measured wrench is drawn raw and pale with its display low-pass over it
    (:data:`~sim.insertion.figure_style.DISPLAY_FILTER`); each panel states the RMSE of
    the raw signal against the reference, per method. Labels go on the first panel.

    Parameters
    ----------
    axes : sequence of matplotlib.axes.Axes
        Six panels, Fx, Fy, Fz, Mx, My, Mz.
    results : dict of str to ExecutionResult
        Executions by method.
    """
    rmse = {m: channel_rmse(r.measured_wrench, r.expected_wrench) for m, r in results.items()}
    for i, ax in enumerate(axes):
        for m, r in results.items():
            c, name = COLORS.get(m, "tab:gray"), LABELS.get(m, m)
            label = f"measured, tracking {name}"
            measured_line(ax, r.t, r.measured_wrench[:, i], c, label=label if i == 0 else None)
            reference_line(
                ax, r.t, r.expected_wrench[:, i], c, label=f"reference: {name}" if i == 0 else None
            )
        rms = ", ".join(f"{m} {v[i]:#.3g}" for m, v in rmse.items())
        ax.set_title(f"RMSE {rms} {UNITS[i]}", loc="right", fontsize=7, pad=2)
        ax.set_ylabel(f"{CH[i]} ({UNITS[i]})")
        ax.grid(alpha=0.3)


def _wrench_panels(out: Path, robot, peg, h, by_method) -> Path:
    """Fig. 7/9: forces and torques, each method's reference (dashed) and measured (solid)."""
    plt = _plt()
    fig, axes = plt.subplots(6, 1, figsize=(7, 11.5), sharex=True)
    execution_wrench(axes, by_method)
    axes[-1].set_xlabel("t (s)")
    stops = [f"{m}: {r.stop_reason}" for m, r in by_method.items() if r.stop_reason]
    title = (
        f"{robot} {peg}, depth {100 * h:.0f} cm: forces and torques during execution\n"
        f"measured: raw (pale) and through a {DISPLAY_FILTER};\n"
        "references through the same; the RMSE (of the raw signals) above each panel"
    )
    if stops:
        title += "\n" + "; ".join(stops)[:110]
    fig.suptitle(title, fontsize=9)
    fig.legend(fontsize=7, ncol=2, loc="lower center", bbox_to_anchor=(0.5, 0.0))
    return save_figure(
        fig, out / f"fig7_execution_forces_{_tag(robot, peg)}.png", rect=(0, 0.04, 1, 1)
    )


def phase_panel(ax, results: dict, tau: float) -> None:
    """Draw progress over time: the ideal (black dashed) and each method's, durations labelled.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    results : dict of str to ExecutionResult
        Executions by method.
    tau : float
        Ideal duration (s) of the movement without phase stopping.
    """
    t_end = max(r.t[-1] for r in results.values())
    t_id = np.linspace(0, t_end, 300)
    ax.plot(
        t_id,
        np.minimum(t_id / tau, 1.0),
        "k--",
        lw=1.2,
        zorder=5,  # the ideal on top of the measured progress
        label="ideal (no phase stopping)",
    )
    lag = 0.0
    for m, r in results.items():
        ideal = np.minimum(np.asarray(r.t) / tau, 1.0)
        lag = max(lag, float(np.max(np.abs(ideal - np.asarray(r.progress)))))
        ax.plot(
            r.t,
            r.progress,
            color=COLORS.get(m, "tab:gray"),
            lw=1.4,
            label=f"{LABELS.get(m, m)}: {r.relative_duration:.3f}× ideal"
            + (" (stopped)" if r.protective_stop else ""),
        )
    if lag < OVERLAP:
        ax.text(
            0.98,
            0.05,
            f"the curves overlap: phase stopping held the progress back by at most {lag:.3f}",
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize=8,
        )
    ax.set_xlabel("t (s)")
    ax.set_ylabel("progress s = -ln(x)/α_x")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")


def _execution_panels(out: Path, robot, peg, h, results) -> list[Path]:
    plt = _plt()
    by_method = {r.info["method"]: r for r in results}
    if "lwr" not in by_method:
        return []
    paths = [_wrench_panels(out, robot, peg, h, by_method)]
    # Fig. 8/10: phase, and below it how far each run fell behind the ideal
    fig, (ax, ax_lag) = plt.subplots(
        2, 1, figsize=(7, 5.0), sharex=True, gridspec_kw={"height_ratios": (2, 1)}
    )
    tau = by_method["lwr"].tau
    phase_panel(ax, by_method, tau)
    ax.set_xlabel("")
    for m, r in by_method.items():
        lag = np.minimum(np.asarray(r.t) / tau, 1.0) - np.asarray(r.progress)
        ax_lag.plot(r.t, lag, color=COLORS.get(m, "tab:gray"), lw=1.2)
    ax_lag.axhline(0.0, color="k", ls="--", lw=0.8)
    ax_lag.set_xlabel("t (s)")
    ax_lag.set_ylabel("progress behind\nthe ideal, s_ideal − s", fontsize=8)
    ax_lag.grid(alpha=0.3)
    ax.set_title(f"{robot} {peg}, depth {100 * h:.0f} cm: phase evolution", fontsize=9)
    paths.append(save_figure(fig, out / f"fig8_phase_{_tag(robot, peg)}.png"))
    return paths


def _overview_column(ax_r, ax_d, sel) -> None:
    """One condition: force RMSE and time / ideal per depth and method, then mean ± std."""
    methods = sorted({r.info["method"] for r in sel}, key=lambda m: (m != "lwr", m))
    depths = sorted({r.info["depth"] for r in sel})
    x_all = len(depths) + 0.6  # the summary over the depths, apart
    for k, m in enumerate(methods):
        rs = {r.info["depth"]: r for r in sel if r.info["method"] == m}
        dx = (k - (len(methods) - 1) / 2) * 0.12
        x = np.arange(len(depths)) + dx
        c = COLORS.get(m, "tab:gray")
        for ax, val in ((ax_r, lambda r: r.force_rmse()), (ax_d, lambda r: r.relative_duration)):
            v = np.array([val(rs[d]) if d in rs else np.nan for d in depths])
            ax.plot(x, v, "o-", color=c, lw=0.8, ms=5, label=LABELS.get(m, m))
            ok = v[np.isfinite(v)]
            if len(depths) > 1 and len(ok):
                sd = float(np.std(ok, ddof=1)) if len(ok) > 1 else 0.0
                ax.errorbar(x_all + dx, ok.mean(), sd, fmt="D", color=c, capsize=3, ms=5)
        for xi, d in zip(x, depths, strict=True):
            if d in rs and rs[d].protective_stop:
                ax_r.annotate("stop", (xi, rs[d].force_rmse()), fontsize=7, rotation=90)
    n = len(depths)
    ticks, names = list(range(n)), [f"{100 * d:.0f}" for d in depths]
    if n > 1:
        ticks, names = [*ticks, x_all], [*names, f"mean ± std\n(n = {n} depths)"]
    for ax in (ax_r, ax_d):
        ax.set_xticks(ticks, names)
        ax.set_xlim(-0.5, ticks[-1] + 0.5)
        ax.margins(y=0.15)
        ax.grid(alpha=0.3, axis="y")
        ax.ticklabel_format(axis="y", useOffset=False)
    ax_r.set_ylim(bottom=0)
    ax_d.axhline(1.0, color="k", ls="--", lw=0.8, label="ideal (1.0)")
    ax_r.set_ylabel("force RMSE (N)")
    ax_d.set_ylabel("time / ideal")
    ax_r.set_xlabel("depth (cm)")
    ax_d.set_xlabel("depth (cm), one execution each")


def _overview(out: Path, exec_results) -> Path:
    plt = _plt()
    conds = sorted({(r.info["robot"], r.info["peg"], r.scheme) for r in exec_results})
    fig, axes = plt.subplots(2, len(conds), figsize=(4.6 * len(conds), 6.4), squeeze=False)
    for j, cond in enumerate(conds):
        sel = [r for r in exec_results if (r.info["robot"], r.info["peg"], r.scheme) == cond]
        _overview_column(axes[0, j], axes[1, j], sel)
        axes[0, j].set_title(f"{cond[0]} {cond[1]}\n{cond[2]}", fontsize=9)
    fig.legend(*axes[1, 0].get_legend_handles_labels(), loc="lower center", ncol=3, fontsize=7)
    return save_figure(fig, out / "insertion_overview.png", rect=(0, 0.05, 1, 1))


def _ilc_column(ax, ax_f, runs) -> None:
    """One condition: the change of RMSE and duration over repetitions; Fz first and last."""
    info = runs[0].info
    reps = [r.info["repetition"] for r in runs]
    for values, unit, style, what in (
        ([r.force_rmse() for r in runs], " N", "o-", "force RMSE"),
        ([r.relative_duration for r in runs], "", "s:", "time / ideal"),
    ):
        v = np.asarray(values)
        ax.plot(
            reps,
            100 * (v / v[0] - 1),
            style,
            color="k" if unit else "0.45",
            label=f"{what} (repetition {reps[0]}: {v[0]:.3f}{unit})",
        )
    ax.axhline(0.0, color="0.6", lw=0.8)
    lo, hi = ax.get_ylim()
    ax.set_ylim(min(lo, -2.0), max(hi, 2.0))  # a change of a few per mille stays small
    ax.set_xticks(reps)
    ax.set_xlabel("repetition")
    ax.set_ylabel(f"change from repetition {reps[0]} (%)")
    ax.set_title(
        f"{info['robot']} {info['peg']}, {100 * info['depth']:.0f} cm: learned feed-forward",
        fontsize=9,
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    first, last = runs[0], runs[-1]
    for run, colour in ((first, "0.6"), (last, "0.1")):  # light: first, dark: last
        label = f"measured, repetition {run.info['repetition']}"
        measured_line(ax_f, run.t, run.measured_wrench[:, 2], colour, label=label)
    reference_line(
        ax_f,
        first.t,
        first.expected_wrench[:, 2],
        COLORS["lwr"],
        label="reference: generalized (LWR) Fz",
    )
    ax_f.set_xlabel("t (s)")
    ax_f.set_ylabel("Fz (N)")
    ax_f.set_title(f"measured: raw (pale) and through a\n{DISPLAY_FILTER}", fontsize=7)
    ax_f.grid(alpha=0.3)
    ax_f.legend(fontsize=7)


def _ilc_figure(out: Path, ilc_results) -> Path | None:
    ilc_results = [runs for runs in ilc_results if runs]
    if not ilc_results:
        return None
    plt = _plt()
    n = len(ilc_results)
    fig, axes = plt.subplots(2, n, figsize=(4.8 * n, 6.6), squeeze=False)
    for j, runs in enumerate(ilc_results):
        _ilc_column(axes[0, j], axes[1, j], runs)
    return save_figure(fig, out / "insertion_ilc.png")


def _schemes_figure(out: Path, exec_results) -> Path | None:
    schemes = sorted({r.scheme for r in exec_results})
    if len(schemes) < 2:
        return None
    plt = _plt()
    conds = sorted({(r.info["robot"], r.info["peg"]) for r in exec_results})
    methods = sorted({r.info["method"] for r in exec_results}, key=lambda m: (m != "lwr", m))
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    labels = []
    vals_r, vals_d = [], []
    for robot, peg in conds:
        for m in methods:
            labels.append(f"{robot}\n{peg}\n{m}")
            row_r, row_d = [], []
            for sc in schemes:
                rs = [
                    r
                    for r in exec_results
                    if (r.info["robot"], r.info["peg"], r.scheme, r.info["method"])
                    == (robot, peg, sc, m)
                ]
                row_r.append(np.mean([r.force_rmse() for r in rs]) if rs else np.nan)
                row_d.append(np.mean([r.relative_duration for r in rs]) if rs else np.nan)
            vals_r.append(row_r)
            vals_d.append(row_d)
    vals_r, vals_d = np.array(vals_r), np.array(vals_d)
    x = np.arange(len(labels))
    w = 0.8 / len(schemes)
    for k, sc in enumerate(schemes):
        grey = str(0.3 + 0.45 * k / max(1, len(schemes) - 1))  # schemes in greys: colour = method
        axes[0].bar(x + (k - (len(schemes) - 1) / 2) * w, vals_r[:, k], w, color=grey, label=sc)
        axes[1].plot(x + (k - (len(schemes) - 1) / 2) * w, vals_d[:, k], "o", color=grey, label=sc)
    axes[1].axhline(1.0, color="k", ls="--", lw=0.8, label="ideal (1.0)")
    axes[1].ticklabel_format(axis="y", useOffset=False)
    for ax, yl in zip(axes, ("mean force RMSE (N)", "mean time / ideal"), strict=True):
        ax.set_xticks(x, labels, fontsize=7)
        ax.set_xlabel("robot, peg, method")
        ax.set_ylabel(yl)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=7)
    fig.suptitle("execution schemes side by side (mean over the evaluation depths)", fontsize=9)
    return save_figure(fig, out / "insertion_schemes.png")


def write_all(out: Path, cfg, libraries, fitted, exec_results, ilc_results) -> list[Path]:
    """Write every figure of the experiment into ``out``; returns the paths."""
    out = Path(out)
    paths: list[Path] = []
    h = cfg.fig_depth
    for (robot, peg), library in libraries.items():
        movement, models = fitted[(robot, peg)]
        paths += _library_panels(out, robot, peg, library, movement, models["lwr"], h)
        sel = [
            r
            for r in exec_results
            if (r.info["robot"], r.info["peg"]) == (robot, peg)
            and abs(r.info["depth"] - h) < 1e-9
            and r.scheme == cfg.schemes[0]
        ]
        if sel:
            paths += _execution_panels(out, robot, peg, h, sel)
    if exec_results:
        paths.append(_overview(out, exec_results))
    p = _ilc_figure(out, ilc_results)
    if p is not None:
        paths.append(p)
    p = _schemes_figure(out, exec_results)
    if p is not None:
        paths.append(p)
    return paths
