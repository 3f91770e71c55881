"""Station figures (matplotlib, Agg): Pareto front, TCP trace, configuration space, takt, Gantt, tracking.

Each segment's joint motions are :mod:`.joint_figures`, drawn in the same style.

Drawing only: what is drawn comes from :mod:`.geometry` (bodies, robot, clipping) and
:mod:`.cspace` (the clearance grid). One function per figure; each saves ``<stem>.png`` and
``<stem>.svg`` (through :func:`ecomotion.results.io.atomic_output`) and returns the paths.
Velocity tuned is drawn dashed in blue, optimised solid in orange, limits
dotted in red, throughout.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.fonttype"] = "none"  # SVG text as text (editable, searchable), not glyph paths: faster
import matplotlib.pyplot as plt  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from ..export.cycle import sample_motion  # noqa: E402
from ..results.io import atomic_output  # noqa: E402
from ..dynamics.trajectory import MidpointTrajectory  # noqa: E402
from .cspace import clearance_grid, motion_bounds  # noqa: E402
from ..geometry.kinematics import tcp_positions  # noqa: E402
from .geometry import body_faces, body_lines, clip_polygon, densify, robot_points  # noqa: E402
from .tables import front, tradeoff, tradeoff_text  # noqa: E402

STYLE = {"velocity_tuned": {"color": "tab:blue", "ls": "--", "label": "velocity tuned"},
         "optimized": {"color": "tab:orange", "ls": "-", "label": "optimised"}}
LIMIT = {"color": "tab:red", "ls": ":", "lw": 1.0}
EXTS = ("png", "svg")


def save(fig, stem: str | Path, dpi: int = 110, close: bool = True) -> list[Path]:
    """Save ``fig`` as PNG and SVG next to each other (atomically, :func:`ecomotion.results.io.atomic_output`) and
    close it (unless ``close`` is false: a figure drawn again)."""
    stem = Path(stem)
    out = []
    for ext in EXTS:
        path = stem.with_name(f"{stem.name}.{ext}")
        with atomic_output(path) as tmp:
            fig.savefig(tmp, format=ext, dpi=dpi)
        out.append(path)
    if close:
        plt.close(fig)
    return out


def sample_times(traj: MidpointTrajectory, n: int = 800) -> np.ndarray:
    """At most n times over the trajectory, at least 1 ms apart."""
    T = traj.duration
    return np.linspace(0.0, T, max(2, min(n, int(T / 1e-3) + 1)))


def ce_text(c: float) -> str:
    """A weight as the figures write it: 0, 1e-8, ..."""
    return "0" if c == 0 else f"{c:.0e}".replace("e-0", "e-")


# -- Pareto front --------------------------------------------------------------------------
def pareto_figure(pareto: pd.DataFrame, title: str, stem: str | Path, longer: float = 0.10) -> list[Path]:
    """Cycle travel time against energy over the c_e sweep (paper Fig. 5), both measures, both methods."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 5), constrained_layout=True)
    wname = "c_el" if "objective" in pareto and (pareto["objective"] == "electrical").any() else "c_e"
    for ax, col, scale, ylabel, panel in (
            (axes[0], "energy_nm2s", 1e-6, r"energy $\int u^T u\,dt$ [$10^6$ N$^2$m$^2$s]", "paper's measure (Fig. 5)"),
            (axes[1], "electrical_energy_j", 1e-3, "electrical energy estimate [kJ]",
             "motor model (copper losses, braking)")):
        for m in ("velocity_tuned", "optimized"):
            g = pareto[pareto["method"] == m].sort_values("cycle_travel_time_s")
            style = STYLE[m]
            fr = front(pareto, m, col)
            ax.plot(fr["cycle_travel_time_s"], fr[col] * scale, color=style["color"], ls=style["ls"], lw=1.2,
                    label=f"{style['label']} (front)" if m == "optimized" else style["label"])
            full = g[g["complete"]]
            ax.plot(full["cycle_travel_time_s"], full[col] * scale, "o", color=style["color"], ms=6)
            inc = g[~g["complete"]]
            if len(inc):
                ax.plot(inc["cycle_travel_time_s"], inc[col] * scale, "o", mfc="none", color=style["color"], ms=8,
                        label=f"{style['label']}: incomplete cycle")
            for _, r in g.iterrows():
                ax.annotate(f"{wname}={ce_text(r['c_e'])}", (r["cycle_travel_time_s"], r[col] * scale),
                            textcoords="offset points", xytext=(5, 4), fontsize=7, color=style["color"])
        for ce, g in pareto.groupby("c_e"):
            a = g[g["method"] == "velocity_tuned"]
            b = g[g["method"] == "optimized"]
            if len(a) and len(b):
                ax.annotate("", xy=(b["cycle_travel_time_s"].iloc[0], b[col].iloc[0] * scale),
                            xytext=(a["cycle_travel_time_s"].iloc[0], a[col].iloc[0] * scale),
                            arrowprops={"arrowstyle": "->", "color": "0.6", "lw": 0.8})
        tr = tradeoff(pareto, longer, col)
        if tr is not None:
            ax.plot([tr["time_s"]], [tr["energy"] * scale], "x", color="k", ms=9, mew=2,
                    label=f"optimised front at fastest + {tr['longer_pct']:.0f}% travel time")
        # the trade-off under the panel's title, not in the axes, where it covered points and labels
        ax.set_title(panel + "\n" + tradeoff_text(tr, longer).replace(" saves", "\nsaves"), fontsize=9)
        ax.margins(x=0.15, y=0.08)
        ax.set_xlabel("cycle travel time [s]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(handles), fontsize=9)
    what = "the electrical weight c_el of T + c_el E_el" if wname == "c_el" else "the energy weight c_e"
    fig.suptitle(f"{title}: Pareto front over {what} (grey arrows: velocity tuned -> optimised)")
    return save(fig, stem)


# -- the cell and the TCP trace ------------------------------------------------------------
def _set_limits(ax, lo: np.ndarray, hi: np.ndarray) -> None:
    c, half = (lo + hi) / 2, (hi - lo) / 2
    ax.set_xlim(c[0] - half[0], c[0] + half[0])
    ax.set_ylim(c[1] - half[1], c[1] + half[1])
    ax.set_zlim(c[2] - half[2], c[2] + half[2])
    ax.set_box_aspect(tuple(np.maximum(hi - lo, 1e-3)))


def tcp_figure(station, parts: dict[str, list[MidpointTrajectory | None]], title: str,
               stem: str | Path) -> list[Path]:
    """The TCP trace of the whole cycle in the cell (left) and close up (right), both methods.

    ``parts`` maps method -> the trajectory of every segment in cycle order (None where it failed).
    """
    robot = station.robot
    traces = {}
    for m, trajs in parts.items():
        traces[m] = [sample_motion(robot, tr, sample_times(tr, 300))["tcp_position"] for tr in trajs if tr is not None]
    stops = [("home", station.home)] + list(zip(station.weld_names, station.welds))
    stop_xyz = tcp_positions(robot, [q for _, q in stops])
    arm = robot_points(robot, station.home)
    env = [(b.name, body_lines(b)) for b in station.environment]
    faces = [f for b in station.environment for f in body_faces(b)]
    fig = plt.figure(figsize=(15, 7), constrained_layout=True)
    all_tcp = np.vstack([stop_xyz] + [p for ps in traces.values() for p in ps])
    env_pts = np.vstack([arm] + [pts for _, ls in env for pts in ls]) if env else arm
    zoom_lo, zoom_hi = all_tcp.min(0) - 0.25, all_tcp.max(0) + 0.25
    views = ((fig.add_subplot(1, 2, 1, projection="3d"), np.vstack([env_pts, all_tcp]), "the cell", False),
             (fig.add_subplot(1, 2, 2, projection="3d"), None, "close up of the TCP traces", True))
    for ax, pts, sub, clip in views:
        lo, hi = (pts.min(0), pts.max(0)) if pts is not None else (zoom_lo, zoom_hi)
        polys = [c for f in faces for c in [clip_polygon(f, lo, hi)] if len(c) >= 3]
        if polys:
            ax.add_collection3d(Poly3DCollection(polys, facecolor="0.6", edgecolor="none", alpha=0.18),
                                autolim=False)
        for _, ls in env:
            for p in ls:
                p = densify(p) if clip else p
                ax.plot(p[:, 0], p[:, 1], p[:, 2], color="0.45", lw=0.6, axlim_clip=clip)
        ax.plot(arm[:, 0], arm[:, 1], arm[:, 2], "-o", color="0.3", lw=2.5, ms=3, alpha=0.6, axlim_clip=clip,
                label="robot at home")
        for m, ps in traces.items():
            for i, p in enumerate(ps):
                ax.plot(p[:, 0], p[:, 1], p[:, 2], color=STYLE[m]["color"], ls=STYLE[m]["ls"], lw=1.4,
                        label=STYLE[m]["label"] if i == 0 else None, axlim_clip=clip)
        ax.scatter(stop_xyz[1:, 0], stop_xyz[1:, 1], stop_xyz[1:, 2], color="k", s=12, label="welds",
                   axlim_clip=clip)
        ax.scatter(stop_xyz[:1, 0], stop_xyz[:1, 1], stop_xyz[:1, 2], color="tab:green", s=40, marker="s",
                   label="home (TCP)", axlim_clip=clip)
        if clip and len(stops) <= 30:
            for (name, _), p in zip(stops[1:], stop_xyz[1:]):
                ax.text(p[0], p[1], p[2] + 0.02, name.replace("stud_", ""), fontsize=6, axlim_clip=clip)
        _set_limits(ax, lo, hi)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(sub)
        ax.view_init(elev=28, azim=-60)
    views[0][0].legend(loc="upper left", fontsize=8)
    fig.suptitle(title)
    return save(fig, stem)


# -- configuration space (two joints) ------------------------------------------------------
def cspace_figure(station, trajectories: dict[float, dict[str, list[MidpointTrajectory | None]]], title: str,
                  stem: str | Path, grid=None) -> list[Path]:
    """The paper's Fig. 3b: the two joints' plane with the region closer than d_c shaded, and the motions.

    One panel per c_e; ``trajectories[c_e][method]`` lists every segment's trajectory in cycle order.
    The window is :func:`~ecomotion.report.cspace.motion_bounds` unless a ``grid``
    (:func:`~ecomotion.report.cspace.clearance_grid`) is given.
    """
    robot = station.robot
    a, b, phi = grid if grid is not None else clearance_grid(station, bounds=motion_bounds(station, trajectories))
    d_c = station.settings.clearance_m
    k = len(trajectories)
    fig, axes = plt.subplots(1, k, figsize=(6.2 * k, 5.8), squeeze=False, constrained_layout=True)
    A, B = np.degrees(a), np.degrees(b)
    stops = np.degrees(np.array([station.home, *station.welds]))
    for ax, (ce, methods) in zip(axes[0], sorted(trajectories.items())):
        ax.contourf(A, B, (phi < d_c).astype(float), levels=[0.5, 1.5], colors=["0.6"], alpha=0.8)
        ax.contour(A, B, phi, levels=[d_c], colors="0.3", linewidths=0.8)
        cs = ax.contour(A, B, phi, levels=[0.1, 0.2, 0.4], colors="0.75", linewidths=0.6)
        ax.clabel(cs, fmt=lambda v: f"{v:.1f} m", fontsize=6)
        for m, trajs in methods.items():
            ok = [tr for tr in trajs if tr is not None]
            T = sum(tr.duration for tr in ok)
            for i, tr in enumerate(ok):
                q = np.degrees(tr.q)
                ax.plot(q[:, 0], q[:, 1], color=STYLE[m]["color"], ls=STYLE[m]["ls"], lw=1.8,
                        label=f"{STYLE[m]['label']} (cycle T = {T:.2f} s)" if i == 0 else None)
                mid = len(q) // 2
                ax.annotate("", xy=q[mid + 1], xytext=q[mid],
                            arrowprops={"arrowstyle": "->", "color": STYLE[m]["color"], "lw": 1.5})
        ax.plot(*stops[0], "s", color="tab:green", ms=8, label="home")
        ax.plot(stops[1:, 0], stops[1:, 1], "o", color="k", ms=6, label="welds")
        for name, p in zip(station.weld_names, stops[1:]):
            ax.annotate(name, p, textcoords="offset points", xytext=(5, 5), fontsize=8)
        ax.plot([], [], "s", color="0.6", ms=10, label=f"clearance < d_c = {d_c * 1000:.0f} mm")
        ax.set_xlabel(f"{robot.joint_names[0]} [deg]")
        ax.set_ylabel(f"{robot.joint_names[1]} [deg]")
        ax.set_title(f"c_e = {ce_text(ce)}")
        ax.set_xlim(A[0], A[-1])
        ax.set_ylim(B[0], B[-1])
        ax.legend(loc="lower left", fontsize=8)
        ax.grid(alpha=0.2)
    fig.suptitle(title)
    return save(fig, stem)


# -- a line's stations against its takt ----------------------------------------------------
PART_COLORS = {"travel": "tab:orange", "approach_depart": "tab:olive", "process": "tab:gray", "fixed": "0.8"}


def takt_figure(line: pd.DataFrame, title: str, stem: str | Path) -> list[Path]:
    """Per weight one panel: every station (flow order) as two stacked bars of cycle time (velocity tuned
    hatched, optimised plain) split into travel / approach-depart / process / fixed, against the takt line."""
    from .cycle_time import PARTS

    line = line[line["method"].isin(("velocity_tuned", "optimized"))]
    weights = sorted(line["c_e"].unique())
    fig, axes = plt.subplots(1, len(weights), figsize=(3.2 + 2.6 * len(weights), 4.8), sharey=True,
                             constrained_layout=True, squeeze=False)
    stations = line.drop_duplicates("position").sort_values("position")["station"].tolist()
    wname = "c_el" if (line["objective"] == "electrical").any() else "c_e"
    for ax, ce in zip(axes[0], weights):
        g = line[line["c_e"] == ce]
        for k, m in enumerate(("velocity_tuned", "optimized")):
            rows = g[g["method"] == m].set_index("position").reindex(range(len(stations)))
            x = np.arange(len(stations)) + (k - 0.5) * 0.38
            bottom = np.zeros(len(stations))
            for part, col in PARTS.items():
                v = rows[col].to_numpy(float)
                ax.bar(x, np.nan_to_num(v), 0.36, bottom=bottom, color=PART_COLORS[part],
                       hatch="//" if m == "velocity_tuned" else None, edgecolor="k", lw=0.5,
                       label=part.replace("_", "/") if k == 1 else None)
                bottom += np.nan_to_num(v)
            ran = rows["cycle_time_s"].notna().to_numpy()
            for xi, b, bn, r in zip(x, bottom, rows["bottleneck"].fillna(False).to_numpy(bool), ran):
                ax.annotate((f"{b:.1f}" + ("\nbottleneck" if bn else "")) if r else "not run\nat this\nweight",
                            (xi, b), textcoords="offset points", xytext=(0, 2), ha="center", va="bottom", fontsize=7)
        ax.axhline(float(g["takt_s"].iloc[0]), **LIMIT, label=f"takt {float(g['takt_s'].iloc[0]):g} s")
        ax.set_xticks(np.arange(len(stations)), stations, rotation=20, ha="right", fontsize=8)
        ax.set_title(f"{wname} = {ce_text(ce)}", fontsize=9)
        ax.grid(alpha=0.3, axis="y")
        ax.margins(y=0.12)
    axes[0][0].set_ylabel("cycle time [s]")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(handles), fontsize=9)
    fig.suptitle(f"{title}: cycle time per station against the takt (hatched: velocity tuned, plain: optimised)",
                 fontsize=10)
    return save(fig, stem)


def takt_energy_figure(line: pd.DataFrame, title: str, stem: str | Path) -> list[Path]:
    """Energy at the line's takt per station (issue 30): velocity tuned and optimised at their best single
    weight that meets the takt, and the allocation per segment; markers: the allocation at the takt 1 s
    shorter and longer; the slack and the bottleneck written above."""
    at = line[line["method"] == "at_takt"].sort_values("position")
    fig, ax = plt.subplots(figsize=(4.0 + 1.8 * max(len(at), 1), 5.2), constrained_layout=True)
    x = np.arange(len(at))
    bars = (("velocity_tuned_energy_kj", "velocity tuned, best single weight", "0.75", "//"),
            ("single_weight_energy_kj", "optimised, best single weight", "tab:blue", None),
            ("electrical_energy_kj", "allocation per segment", "tab:green", None))
    for k, (col, label, color, hatch) in enumerate(bars):
        v = at[col].to_numpy(float)
        ax.bar(x + (k - 1) * 0.26, np.nan_to_num(v), 0.24, color=color, hatch=hatch, edgecolor="k", lw=0.5,
               label=label)
    xa = x + 0.26
    ax.plot(xa, at["takt_minus_1s_energy_kj"].to_numpy(float), "k^", ms=6, label="allocation at takt - 1 s")
    ax.plot(xa, at["takt_plus_1s_energy_kj"].to_numpy(float), "kv", ms=6, label="allocation at takt + 1 s")
    top = np.nanmax(np.r_[at[[b[0] for b in bars] + ["takt_minus_1s_energy_kj"]].to_numpy(float).ravel(), 1e-9])
    for xi, (_, r) in zip(x, at.iterrows()):
        txt = (f"slack {r['slack_s']:+.2f} s" if np.isfinite(r["slack_s"]) else "incomplete")
        txt += "" if r["meets_takt"] or not np.isfinite(r["slack_s"]) else \
            f"\ncannot meet the takt\n(fastest cycle {r['takt_s'] - r['slack_s']:.2f} s)"
        ax.annotate(txt + ("\nbottleneck" if r["bottleneck"] else ""), (xi, 1.02 * top), ha="center", va="bottom",
                    fontsize=8)
    ax.set_xticks(x, at["station"].tolist(), rotation=20, ha="right", fontsize=8)
    ax.set_ylim(0, 1.25 * top)
    ax.set_ylabel("electrical energy per cycle [kJ]")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)  # below: never over a bar
    takt = float(at["takt_s"].iloc[0]) if len(at) else float("nan")
    ax.set_title(f"{title}: energy at the takt of {takt:g} s", fontsize=10)
    return save(fig, stem)


# -- a cell's robots in time ------------------------------------------------------------------
GANTT_COLORS = {"move": "tab:blue", "approach": "tab:cyan", "depart": "tab:cyan", "weld": "tab:orange",
                "wait": "tab:red", "done": "0.85"}


def gantt_figure(schedule: pd.DataFrame, title: str, stem: str | Path) -> list[Path]:
    """Every robot's cycle as a timeline (moving, approach/depart, welding, waiting, done): the
    coordinated cell (:data:`~ecomotion.results.columns.CELL_SCHEDULE` rows); each wait labelled with its length."""
    robots = list(dict.fromkeys(schedule["robot"]))
    end = float(schedule["end_s"].max()) if len(schedule) else 1.0
    fig, ax = plt.subplots(figsize=(12, 1.2 + 0.9 * len(robots)))
    for y, r in enumerate(robots):
        rows = schedule[schedule["robot"] == r]
        for _, p in rows.iterrows():
            if p["duration_s"] <= 0:
                continue
            ax.broken_barh([(p["start_s"], p["duration_s"])], (y - 0.35, 0.7), facecolors=GANTT_COLORS[p["kind"]],
                           edgecolor="white" if p["kind"] != "wait" else "darkred", linewidth=0.5,
                           hatch="//" if p["kind"] == "wait" else None)
            if p["kind"] == "wait":
                ax.text(p["start_s"] + 0.5 * p["duration_s"], y, f"wait {p['duration_s']:.2f} s", ha="center",
                        va="center", fontsize=7, color="darkred",
                        bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1})
            elif p["kind"] == "move" and p["duration_s"] > 0.04 * end:
                ax.text(p["start_s"] + 0.5 * p["duration_s"], y, p["segment"], ha="center", va="center", fontsize=6,
                        color="white")
    ax.set(yticks=range(len(robots)), yticklabels=robots, ylim=(len(robots) - 0.2, -0.7), xlim=(0, end * 1.01))
    ax.set_xlabel("time in the cycle [s]")
    handles = [matplotlib.patches.Patch(facecolor=c, label=k.replace("approach", "approach / depart"),
                                        hatch="//" if k == "wait" else None) for k, c in GANTT_COLORS.items() if k != "depart"]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=len(handles), fontsize=8, frameon=False)
    ax.grid(axis="x", alpha=0.3)
    ax.set_title(title)
    fig.tight_layout()
    return save(fig, stem)


# -- tracking under model error -----------------------------------------------------------------
TRACKING_STYLE = {"lqr": {"color": "tab:orange", "ls": "-", "marker": "o", "label": "LQR + feedforward"},
                  "pd": {"color": "tab:blue", "ls": "--", "marker": "s", "label": "PD + feedforward"}}


def tracking_figure(rows: pd.DataFrame, title: str, stem: str | Path, top_mm: float = 5.0) -> list[Path]:
    """Per weight one column, per segment: the clearance less d_c of the planned motion and of the tracked one
    on its worst arm (LQR, PD; top, drawn up to ``top_mm`` above d_c, larger values at the top edge), the
    clearance the tracking used (planned less tracked, worst arm; middle) and the largest TCP deviation over
    the arms (bottom); ``rows``: the tracking jobs' rows (TRACKING)."""
    sim = rows[rows["status"].isin(("ok", "diverged"))]
    weights = sorted(sim["c_e"].unique())
    fig, axes = plt.subplots(3, max(1, len(weights)), figsize=(2.0 + 3.4 * max(1, len(weights)), 8.4),
                             sharex=True, sharey="row", constrained_layout=True, squeeze=False)
    dc = float(sim["clearance_required_m"].iloc[0]) if len(sim) else 0.01
    allowed = float(sim["min_clearance_allowed_m"].iloc[0]) if len(sim) else 0.0
    lowest = float(np.min(np.concatenate([sim["min_clearance_m"][sim["status"].eq("ok")].to_numpy(),
                                          sim["planned_clearance_m"].to_numpy(), [dc]])))
    bottom = min(-1.0, 1.2e3 * (lowest - dc))  # [mm] below d_c
    for j, ce in enumerate(weights):
        g = sim[sim["c_e"] == ce]
        up, mid, down = axes[0][j], axes[1][j], axes[2][j]
        planned = g.groupby("segment")["planned_clearance_m"].min()
        up.plot(planned.index, np.minimum(1e3 * (planned.to_numpy() - dc), top_mm), color="0.5", lw=1.0,
                label="planned")
        for ctrl, st in TRACKING_STYLE.items():
            c = g[g["controller"] == ctrl]
            if not len(c):
                continue
            clr = c.assign(_c=np.where(c["status"].eq("diverged"), -np.inf, c["min_clearance_m"])).groupby("segment")["_c"].min()
            up.plot(clr.index, np.clip(1e3 * (clr.to_numpy() - dc), bottom, top_mm), ms=3, lw=1.0, **st)
            used = planned.loc[clr.index].to_numpy() - clr.to_numpy()
            mid.plot(clr.index, np.minimum(1e3 * used, 1e3 * dc), ms=3, lw=1.0, **st)
            dev = c.groupby("segment")["max_tcp_deviation_m"].max()
            down.plot(dev.index, 1e3 * dev.to_numpy(), ms=3, lw=1.0, **st)
        up.axhline(0.0, **LIMIT, label=f"d_c = {1e3 * dc:g} mm")
        if bottom <= 1e3 * (allowed - dc) <= top_mm:
            up.axhline(1e3 * (allowed - dc), color="k", lw=0.8, ls="-.", label=f"min_clearance_m = {1e3 * allowed:g} mm")
        up.set_ylim(bottom, 1.05 * top_mm)
        up.set_title(f"c_e = {ce_text(ce)}", fontsize=9)
        mid.set_ylim(bottom=0.0)
        down.set_xlabel("segment")
        down.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
        for ax in (up, mid, down):
            ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(f"clearance - d_c, worst arm [mm]\n(above {top_mm:g} mm: at the top edge)", fontsize=8)
    axes[1][0].set_ylabel("clearance used by tracking\n(planned - tracked) [mm]", fontsize=8)
    axes[2][0].set_ylabel("largest TCP deviation\nover the arms [mm]", fontsize=8)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(handles), fontsize=8)
    fig.suptitle(f"{title}: the motions tracked on perturbed arms", fontsize=10)
    return save(fig, stem)
