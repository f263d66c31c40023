"""A study's summary (best cases, the Pareto front of two metrics, failures) and its figures
(each metric against each parameter; the Pareto front).  Figures are matplotlib ``Figure``
objects (no pyplot); the caller saves them."""

from __future__ import annotations

from collections import Counter

import numpy as np

from .metrics import METRICS

__all__ = [
    "pareto_front",
    "summarize",
    "summary_markdown",
    "metric_figure",
    "pareto_figure",
    "best_design_region",
    "region_figure",
]


def pareto_front(a, b, senses=("min", "min")) -> np.ndarray:
    """Indices of the non-dominated points of (a, b), ordered by a (better first).

    A point is dominated if another is at least as good in both and better in one; ``senses``
    says which way is better for each (``"min"`` or ``"max"``).  Non-finite points are left out.

    >>> pareto_front([1, 2, 3, 2], [3, 1, 0, 2]).tolist()
    [0, 1, 2]
    >>> pareto_front([1.0, 2.0], [1.0, 2.0], senses=("max", "min")).tolist()
    [1, 0]
    """
    x = np.asarray(a, dtype=float) * (1.0 if senses[0] == "min" else -1.0)
    y = np.asarray(b, dtype=float) * (1.0 if senses[1] == "min" else -1.0)
    idx = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    order = idx[np.lexsort((y[idx], x[idx]))]
    keep = []
    best_y = np.inf
    last = None
    for i in order:
        if y[i] < best_y:
            keep.append(i)
            best_y = y[i]
            last = (x[i], y[i])
        elif last is not None and (x[i], y[i]) == last:  # an equal point is not dominated
            keep.append(i)
    return np.array(keep, dtype=int)


def _ok(table) -> np.ndarray:
    return np.asarray(table["status"]) == "ok"


def _row(study, table, i) -> dict:
    out = {"case": int(table["case"][i]), "case_id": str(table["case_id"][i])}
    out.update({p.name: float(table[p.name][i]) for p in study.parameters})
    out.update({m: float(table[m][i]) for m in study.metrics})
    return out


def summarize(study, table) -> dict:
    """Plain data: counts, the ``top`` best cases by ``study.best``, the Pareto front of
    ``study.pareto``, and the failure reasons with their counts."""
    ok = _ok(table)
    sense = METRICS[study.best].sense
    values = np.asarray(table[study.best], dtype=float)
    key = np.where(ok, values if sense == "min" else -values, np.nan)  # inf ranks last
    ranked = [i for i in np.argsort(key, kind="stable") if not np.isnan(key[i])][: study.top]
    summary = {
        "name": study.name,
        "plant": study.plant,
        "n_cases": int(len(ok)),
        "n_ok": int(ok.sum()),
        "n_failed": int((~ok).sum()),
        "best_by": study.best,
        "best_sense": sense,
        "best": [_row(study, table, i) for i in ranked],
    }
    if study.pareto is not None:
        ma, mb = study.pareto
        a = np.where(ok, table[ma], np.nan)
        b = np.where(ok, table[mb], np.nan)
        front = pareto_front(a, b, (METRICS[ma].sense, METRICS[mb].sense))
        summary["pareto"] = {
            "metrics": [ma, mb],
            "senses": [METRICS[ma].sense, METRICS[mb].sense],
            "cases": [_row(study, table, i) for i in front],
        }
    reasons = Counter(str(r) for r, good in zip(table["reason"], ok) if not good)
    summary["failures"] = [{"reason": r, "cases": n} for r, n in reasons.most_common(20)]
    return summary


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def summary_markdown(study, summary: dict) -> str:
    """The summary as Markdown: counts, best cases, Pareto front, failure reasons."""
    names = [p.name for p in study.parameters]
    cols = ["case_id"] + names + list(study.metrics)

    def table(rows):
        head = "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n"
        return head + "".join(
            "| " + " | ".join(r[c] if c == "case_id" else _fmt(r[c]) for c in cols) + " |\n"
            for r in rows
        )

    text = [
        f"# Study {summary['name']}\n",
        f"{summary['n_cases']} cases on the {summary['plant']} plant: {summary['n_ok']} ok, "
        f"{summary['n_failed']} failed.\n",
        f"## Best {len(summary['best'])} by {summary['best_by']} "
        f"({'lower' if summary['best_sense'] == 'min' else 'higher'} is better)\n",
        table(summary["best"]),
    ]
    if "pareto" in summary:
        ma, mb = summary["pareto"]["metrics"]
        sa, sb = summary["pareto"]["senses"]
        text += [
            f"## Pareto front: {ma} ({sa}) vs {mb} ({sb})\n",
            table(summary["pareto"]["cases"]),
        ]
    if summary["failures"]:
        text.append("## Failed cases\n")
        text.append(
            "| cases | reason |\n|---|---|\n"
            + "".join(
                f"| {f['cases']} | {f['reason'].replace('|', '/')} |\n" for f in summary["failures"]
            )
        )
    return "\n".join(text)


def metric_figure(study, table, metric: str):
    """One panel per parameter: ``metric`` of every ok case against that parameter's value
    (failed cases as red crosses along the bottom edge)."""
    from matplotlib.figure import Figure

    params = study.parameters
    ncol = min(3, len(params))
    nrow = -(-len(params) // ncol)
    fig = Figure(figsize=(4.2 * ncol, 3.4 * nrow), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrow, ncol, squeeze=False)).ravel()
    ok = _ok(table)
    y = np.asarray(table[metric], dtype=float)
    good = ok & np.isfinite(y)
    m = METRICS[metric]
    for ax, p in zip(axes, params):
        x = np.asarray(table[p.name], dtype=float)
        ax.scatter(x[good], y[good], s=10, alpha=0.6)
        if (~ok).any():
            ax.plot(
                x[~ok],
                np.full(int((~ok).sum()), 0.02),
                "x",
                color="tab:red",
                transform=ax.get_xaxis_transform(),
                label="failed",
            )
            ax.legend(loc="best", fontsize="small")
        ax.set_xlabel(p.name)
        ax.set_ylabel(f"{metric} [{m.unit}]")
        ax.grid(True, alpha=0.3)
    for ax in axes[len(params) :]:
        ax.set_visible(False)
    fig.suptitle(f"{study.name}: {metric} ({'higher' if m.sense == 'max' else 'lower'} is better)")
    return fig


def pareto_figure(study, table, summary: dict):
    """The two Pareto metrics of every ok case, the front highlighted."""
    from matplotlib.figure import Figure

    ma, mb = summary["pareto"]["metrics"]
    ok = _ok(table)
    fig = Figure(figsize=(6, 4.5), layout="constrained")
    ax = fig.subplots()
    ax.scatter(np.asarray(table[ma])[ok], np.asarray(table[mb])[ok], s=10, alpha=0.5, label="cases")
    front = summary["pareto"]["cases"]
    ax.plot(
        [r[ma] for r in front],
        [r[mb] for r in front],
        "o-",
        color="tab:red",
        ms=4,
        label="Pareto front",
    )
    ax.set_xlabel(f"{ma} [{METRICS[ma].unit}] ({METRICS[ma].sense})")
    ax.set_ylabel(f"{mb} [{METRICS[mb].unit}] ({METRICS[mb].sense})")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title(study.name)
    return fig


def best_design_region(study, summary: dict):
    """(robot, :class:`~omnikin.FeasibleRegion`) of the best case, or None when no case is ok,
    the study has no wheel-speed limit or its robot is a swerve robot."""
    from ..kinematics.feasibility import feasible_region
    from .parameters import case_robot

    from ..kinematics.swerve import is_swerve

    if not summary["best"] or is_swerve(study.base.robot):  # swerve: `omnikin limits` draws it
        return None
    params = {p.name: summary["best"][0][p.name] for p in study.parameters}
    limit = params.get("wheel_speed_limit", study.base.wheel_speed_limit)
    if limit is None:
        return None
    robot = case_robot(study.base.robot, params, study.parameters)
    return robot, feasible_region(robot, limit)


def region_figure(study, summary: dict):
    """The feasible-speed region of the best design (:func:`omnikin.figures.limits.limits_figure`:
    the ω = 0 polygon, slices at several yaw rates, the 3-D polytope), or None."""
    from ..figures.limits import limits_figure

    found = best_design_region(study, summary)
    if found is None:
        return None
    best = summary["best"][0]
    return limits_figure(
        found[1],
        title=f"{study.name}: feasible speeds of the best design by "
        f"{study.best} (case {best['case_id']})",
    )
