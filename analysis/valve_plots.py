"""Figures of a valve run: velocity field snapshots, leaflet gap and flow-rate series.

  /usr/bin/python3 -m analysis.valve_plots results/valve [--frames opening closing]

reads OUT/valve_thermo.txt (written by inputs/valve.in) and OUT/valve.dump, writes
OUT/valve_series.png (gaps of both valves, flow rate, contraction force against time),
OUT/valve_velocity.png (velocity magnitude when section 1 and when section 2 contract,
the paper's Figure 3) and OUT/valve_summary.csv (cycle figures: net flow per cycle,
backflow fraction, maximum speed, gap ranges). With the deck's run record
OUT/valve_run.txt (period, dt, the scene folder) it also writes the agglomerate series of
the run, OUT/valve_agglomerates.csv, OUT/valve_sizes_all.csv and OUT/valve_agglomerates.png (mean and largest size
against time, near the leaflets and elsewhere; analysis.agglomerates) and the run's
animation OUT/valve_cycle.gif (analysis.valve_animation). --period overrides the record's
period (without a record: the scene generator's, geometry/params.py).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis import checks  # noqa: E402
from analysis.cli import UserError, positive, run_main  # noqa: E402
from analysis.dumps import read_frames  # noqa: E402
from analysis.run_record import read_run_record, run_period, run_scene  # noqa: E402

COLUMNS = ("time", "Q", "vmax", "gap1", "gap2", "n_outside", "F1", "F2")


def read_series(out):
    """OUT/valve_thermo.txt as {column: array}, the columns named by its title line (a
    series of an older deck, without the valves' flows Q1 and Q2, by COLUMNS)."""
    path = os.path.join(out, "valve_thermo.txt")
    with open(path) as fh:
        first = fh.readline()
    names = first[1:].split() if first.startswith("#") else COLUMNS
    checks.nonempty_file(path, "the run's series, written by inputs/valve.in")
    with open(path) as fh:
        if not any(line.strip() and not line.startswith("#") for line in fh):
            raise UserError(f"{path} has no rows (its title line only): the run stopped "
                            f"before its first row; see the run's log")
    try:
        data = np.loadtxt(path, ndmin=2)
    except ValueError as exc:
        raise UserError(f"{path}: not a table of numbers ({exc})") from None
    return {name: data[:, k] for k, name in enumerate(names[:data.shape[1]])}


def flow_figures(s, period):
    """Net flow (integral of Q dt) per complete cycle and the backflow fraction
    (integral of negative Q over the integral of |Q|)."""
    t, q = s["time"], s["Q"]
    dt = np.gradient(t)
    out = {"t_end": float(t[-1]), "vmax": float(np.max(s["vmax"]))}
    # the last thermo row lands a few steps before a cycle's end: count it as complete
    ncycles = int((t[-1] + 0.02 * period) // period)
    per_cycle = [float(np.sum((q * dt)[(t >= k * period) & (t < (k + 1) * period)]))
                 for k in range(ncycles)]
    out["net_flow_per_cycle"] = float(np.mean(per_cycle)) if per_cycle else float(np.sum(q * dt))
    out["backflow_fraction"] = float(np.sum(np.clip(-q, 0, None) * dt) / max(np.sum(np.abs(q) * dt), 1e-300))
    for g in ("gap1", "gap2"):
        out[f"{g}_min"], out[f"{g}_max"] = float(np.min(s[g])), float(np.max(s[g]))
    out["n_outside_max"] = int(np.max(s["n_outside"]))
    return out


def escaped_fluid(frame, dx, lx, fluid_types, solid_types):
    """Fluid particles (of fluid_types) beyond the walls in one dump frame: |y| more than
    dx/2 beyond the outermost solid particle (of solid_types) on their side, in their 2 dx
    wide column of x and the two next to it (periodic in x). Unlike the deck's n_outside (a
    fixed |y| bound, which a flexible section bulging outward under a strong force
    legitimately exceeds), this follows the walls wherever they move, so it counts only
    fluid that got through one."""
    _, _, d = frame
    solid = np.isin(d["type"], solid_types)
    nb = max(1, int(round(lx / (2 * dx))))
    col = np.floor(np.mod(d["x"], lx) / lx * nb).astype(int) % nb
    up = d["y"] >= 0
    env = np.full((2, nb), -np.inf)
    for side, sel in ((0, up), (1, ~up)):
        m = solid & sel
        np.maximum.at(env[side], col[m], np.abs(d["y"][m]))
    env = np.maximum(np.maximum(env, np.roll(env, 1, axis=1)), np.roll(env, -1, axis=1))
    fluid = np.isin(d["type"], fluid_types)
    side = np.where(up, 0, 1)
    beyond = np.abs(d["y"]) > env[side, col] + 0.5 * dx
    return int(np.count_nonzero(fluid & beyond))


def plot_series(s, png):
    fig, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    ax[0].plot(s["time"], s["gap1"] * 1e3, label="valve 1")
    ax[0].plot(s["time"], s["gap2"] * 1e3, label="valve 2")
    ax[0].set_ylabel("leaflet gap [mm]")
    ax[0].legend()
    ax[1].plot(s["time"], s["Q"] * 1e6, color="k")
    ax[1].axhline(0, color="0.7", lw=0.8)
    ax[1].set_ylabel("flow rate [mm$^2$/s]")
    ax[2].plot(s["time"], s["F1"], label="section 1")
    ax[2].plot(s["time"], s["F2"], label="section 2")
    ax[2].set_ylabel("force per particle [N/m]")
    ax[2].set_xlabel("time [s]")
    ax[2].legend()
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def is_fluid(d, fluid_types):
    """Which atoms of a frame's columns are fluid (all of them when fluid_types is None)."""
    return np.ones(len(d["type"]), bool) if fluid_types is None else np.isin(d["type"], fluid_types)


def plot_velocity(frames, picks, png, fluid_types):
    """Fluid speed (atoms of fluid_types) in each picked frame, the solids in black."""
    fig, axes = plt.subplots(len(picks), 1, figsize=(15, 2.4 * len(picks)), squeeze=False)
    vmax = max(np.max(np.hypot(f[2]["vx"], f[2]["vy"])[is_fluid(f[2], fluid_types)])
               for _, f in picks)
    for ax, (label, (step, bounds, d)) in zip(axes[:, 0], picks):
        fluid = is_fluid(d, fluid_types)
        speed = np.hypot(d["vx"], d["vy"])
        sc = ax.scatter(d["x"][fluid] * 1e3, d["y"][fluid] * 1e3, c=speed[fluid], s=7,
                        cmap="turbo", vmin=0, vmax=vmax, linewidths=0)
        solid = ~fluid
        ax.scatter(d["x"][solid] * 1e3, d["y"][solid] * 1e3, c="k", s=1.5, linewidths=0)
        ax.set_aspect("equal")
        ax.set_title(label)
        ax.set_ylabel("y [mm]")
        fig.colorbar(sc, ax=ax, label="|v| [m/s]", shrink=0.8)
    axes[-1, 0].set_xlabel("x [mm]")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def phase_frames(s, frames):
    """The paper's Figure 3: the dumped frame nearest the middle of each section's last
    active phase (its force above half the maximum: the last cycle, when the flow has
    settled best), as [(label, frame)]; the last frame when no section was pushed. Frame
    times are their steps scaled to the series' last time."""
    times = s["time"]
    step_times = np.array([f[0] for f in frames], dtype=float)
    picks = []
    for label, col in (("section 1 contracting", "F1"), ("section 2 contracting", "F2")):
        active = np.nonzero(s[col] > 0.5 * np.max(s[col]))[0] if np.max(s[col]) > 0 else []
        if len(active):
            active = np.split(active, np.flatnonzero(np.diff(active) > 1) + 1)[-1]
            t_pick = times[active[len(active) // 2]]
            k = int(np.argmin(np.abs(step_times / step_times.max() * times[-1] - t_pick)))
            picks.append((f"{label} (t = {t_pick:.2f} s)", frames[k]))
    return picks or [("last frame", frames[-1])]


def agglomerate_figures(out, rec, scene, quiet=True):
    """Agglomerate series of the run's dump with the scene's near-leaflet regions
    (valve_agglomerates.csv, valve_sizes_all.csv, valve_agglomerates.png); returns the last
    frame's row."""
    from analysis import agglomerates
    rows, dists, _, _ = agglomerates.analyse(
        os.path.join(out, "valve.dump"), **agglomerates.scene_options(scene), dt=rec.get("dt"),
        quiet=quiet)
    agglomerates.write_series(rows, os.path.join(out, "valve_agglomerates.csv"))
    agglomerates.write_all_distributions(rows, dists, os.path.join(out, "valve_sizes_all.csv"))
    agglomerates.plot_mean_size(rows, os.path.join(out, "valve_agglomerates.png"),
                                title=f"sticky particles, eps = {rec.get('eps', float('nan')):g} J")
    return rows[-1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="folder of a valve run")
    ap.add_argument("--period", type=positive,
                    help="contraction cycle (s); default the run record's")
    a = ap.parse_args(argv)
    checks.folder_kind(a.out, "run")
    rec = read_run_record(a.out)
    period = a.period or run_period(rec)
    s = read_series(a.out)
    figs = flow_figures(s, period)
    plot_series(s, os.path.join(a.out, "valve_series.png"))
    frames = read_frames(os.path.join(a.out, "valve.dump"))
    picks = phase_frames(s, frames)
    scene = run_scene(rec)
    if scene is None:
        print(f"analysis.valve_plots: {a.out}/valve_run.txt names no scene folder that exists "
              f"here ({rec.get('geom', 'none recorded')}): no agglomerate series and no "
              f"escaped-fluid count; run from the folder the run was started in",
              file=sys.stderr)
    else:
        checks.dump_fits_scene(os.path.join(a.out, "valve.dump"), scene)
    # without the scene (a run older than the record) the figure cannot tell fluid from solid
    fluid_types = scene.fluid_types if scene else None
    plot_velocity(frames, picks, os.path.join(a.out, "valve_velocity.png"), fluid_types)
    if scene is not None:
        figs["n_escaped_max"] = max(escaped_fluid(f, scene.dx, scene.Lx, scene.fluid_types,
                                                  scene.solid_types) for f in frames)
        last = agglomerate_figures(a.out, rec, scene)
        figs.update(agglomerates_final_mean=last["mean_size"],
                    agglomerates_final_largest=last["largest"],
                    agglomerates_final_mean_near=last["mean_near"],
                    agglomerates_final_mean_far=last["mean_far"])
        # one animation of the run (fluid speed, solids, sticky particles by agglomerate size)
        from analysis.valve_animation import animate
        animate(a.out, scene=scene, dt=float(rec["dt"]) if "dt" in rec else None, quiet=True)
    with open(os.path.join(a.out, "valve_summary.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["quantity", "value"])
        for k, v in figs.items():
            w.writerow([k, v])
    for k, v in figs.items():
        print(f"{k} = {v:.6g}")


if __name__ == "__main__":
    sys.exit(run_main(main, "analysis.valve_plots"))
