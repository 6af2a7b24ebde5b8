"""One animation of a valve run: the fluid's speed, the solids, the sticky particles coloured by
the size of their agglomerate, frame by frame (an animated GIF, for a browser).

  /usr/bin/python3 -m analysis.valve_animation OUT [--gif OUT/valve_cycle.gif] [--fps 6]
        [--dpi 80] [--max-frames 60] [--last-cycle] [--quiet]

Reads OUT/valve.dump (every frame the deck wrote, or with --last-cycle those of the run's last
contraction cycle; --max-frames keeps that many, evenly spread),
OUT/valve_run.txt (dt, the scene) and the scene's valve.json (which types are fluid, sticky,
solid; r* for the agglomerates). Per frame: the plain fluid as small dots coloured by |v| (one
scale for the whole run, its 99th percentile), the wall and leaflet particles in grey and
black, the sticky particles as larger dots coloured by their agglomerate's size (the sweep's
definition, analysis.agglomerates: 1.83 r*, periodic in x), and the time and contraction
phase in the title. Written with matplotlib's Pillow writer (python3-pil, a dependency of
Debian's python3-matplotlib): no ffmpeg needed. analysis.valve_plots (make run) writes it
into the run's folder.
"""
import argparse
import os
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402
from matplotlib.colors import BoundaryNorm  # noqa: E402

from analysis import agglomerates  # noqa: E402
from analysis.checks import run_inputs  # noqa: E402
from analysis.cli import UserError, run_main  # noqa: E402
from analysis.run_record import run_period  # noqa: E402
from analysis.dumps import read_frames  # noqa: E402

SIZE_BOUNDS = [0.5, 1.5, 2.5, 4.5, 8.5, 16.5, 1e9]    # agglomerate size classes: 1, 2, 3-4, ...
SIZE_LABELS = ["1", "2", "3-4", "5-8", "9-16", ">16"]


def pick_frames(n, max_frames):
    """Indices of at most max_frames of n frames, evenly spread, first and last kept."""
    if n <= max_frames:
        return list(range(n))
    return sorted(set(np.rint(np.linspace(0, n - 1, max_frames)).astype(int)))


def agglomerate_sizes(d, sticky, bounds, cutoff):
    """Size of each sticky particle's agglomerate in one frame (periodic in x)."""
    pos = np.column_stack([d["x"][sticky], d["y"][sticky]])
    if not len(pos):
        return np.zeros(0)
    lo, hi = bounds[:2, 0], bounds[:2, 1]       # bounds: 3 x 2, (lo, hi) per dimension
    _, labels = agglomerates.label_agglomerates(pos, lo, hi, (True, False), cutoff)
    return np.bincount(labels)[labels]


def animate(out, gif=None, fps=6, dpi=80, max_frames=60, scene=None, dt=None, quiet=False,
            since=None):
    """Writes the animation of the run in `out` (its frames from time `since` on, all when
    None); returns its path."""
    gif = gif or os.path.join(out, "valve_cycle.gif")
    frames = read_frames(os.path.join(out, "valve.dump"))
    if not frames:
        raise ValueError(f"{out}/valve.dump holds no frame")
    first = 0
    if since is not None:
        times = np.array([f.step for f in frames]) * dt
        first = int(np.searchsorted(times, since - 1e-9 * max(1.0, abs(since))))
        if first >= len(frames):
            raise ValueError(f"{out}/valve.dump has no frame after t = {since:g} s")
    keep = [first + k for k in pick_frames(len(frames) - first, max_frames)]
    fluid_t = set(scene.fluid_types)
    sticky_t = scene.types["sticky"]
    cutoff = agglomerates.default_cutoff(scene.rstar)
    speeds = np.concatenate([np.hypot(frames[k][2]["vx"], frames[k][2]["vy"])[
        np.isin(frames[k][2]["type"], list(fluid_t))] for k in keep])
    vtop = float(np.percentile(speeds, 99)) or 1e-12

    box = frames[0].bounds * 1e3                   # mm
    # the channel is ten times longer than wide: its two halves in two rows
    half = 0.5 * (box[0, 0] + box[0, 1])
    fig = plt.figure(figsize=(10, 5.0))
    axes = [fig.add_axes([0.07, 0.6, 0.9, 0.3]), fig.add_axes([0.07, 0.25, 0.9, 0.3])]
    empty = np.zeros((0, 2))
    cmap = plt.get_cmap("autumn_r", len(SIZE_LABELS))
    norm = BoundaryNorm(SIZE_BOUNDS, cmap.N)
    arts = []
    for ax, (x0, x1) in zip(axes, ((box[0, 0], half), (half, box[0, 1]))):
        ax.set_xlim(x0, x1)
        ax.set_ylim(box[1, 0], box[1, 1])
        ax.set_aspect("equal")
        ax.set_ylabel("y (mm)")
        arts.append((ax.scatter([], [], s=3, c=[], cmap="Blues", vmin=0, vmax=vtop,
                                linewidths=0),
                     ax.scatter([], [], s=3, c="0.25", linewidths=0),
                     ax.scatter([], [], s=9, c=[], cmap=cmap, norm=norm, linewidths=0)))
    axes[-1].set_xlabel("x (mm)")
    cb = fig.colorbar(arts[0][0], cax=fig.add_axes([0.07, 0.1, 0.4, 0.025]),
                      orientation="horizontal")
    cb.set_label("fluid |v| (m/s)")
    cbs = fig.colorbar(arts[0][2], cax=fig.add_axes([0.57, 0.1, 0.4, 0.025]),
                       orientation="horizontal", ticks=[1, 2, 3.5, 6.5, 12.5, 20])
    cbs.ax.set_xticklabels(SIZE_LABELS)
    cbs.ax.set_xlim(0.5, 24.5)
    cbs.set_label("agglomerate size (sticky particles)")
    title = fig.suptitle("")
    t0 = time.time()

    def draw(n):
        k = keep[n]
        step, bounds, d = frames[k]
        xy = np.column_stack([d["x"], d["y"]]) * 1e3
        sticky = d["type"] == sticky_t
        fluid = np.isin(d["type"], list(fluid_t)) & ~sticky
        solid = ~np.isin(d["type"], list(fluid_t))
        sizes = agglomerate_sizes(d, sticky, bounds, cutoff)
        speed = np.hypot(d["vx"], d["vy"])[fluid]
        for fluid_art, solid_art, sticky_art in arts:
            fluid_art.set_offsets(xy[fluid] if fluid.any() else empty)
            fluid_art.set_array(speed)
            solid_art.set_offsets(xy[solid] if solid.any() else empty)
            sticky_art.set_offsets(xy[sticky] if sticky.any() else empty)
            sticky_art.set_array(sizes)
        # agglomerates = sum over particles of 1/size: mean size = particles / agglomerates
        mean = len(sizes) / np.sum(1.0 / sizes) if len(sizes) else float("nan")
        tval = step * dt if dt else float("nan")
        title.set_text(f"t = {tval:.3f} s: mean agglomerate size {mean:.2f}, largest "
                       f"{int(sizes.max()) if len(sizes) else 0}")
        if not quiet:
            print(f"[valve_animation] frame {n + 1}/{len(keep)} (step {step}) "
                  f"[{time.time() - t0:.1f} s]", flush=True)
        return [a for row in arts for a in row] + [title]

    anim = animation.FuncAnimation(fig, draw, frames=len(keep), blit=False)
    anim.save(gif, writer=animation.PillowWriter(fps=fps), dpi=dpi)
    plt.close(fig)
    return gif


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="folder of a valve run (valve.dump, valve_run.txt)")
    ap.add_argument("--gif", help="output file (default OUT/valve_cycle.gif)")
    ap.add_argument("--fps", type=float, default=6.0, help="frames per second (default 6)")
    ap.add_argument("--dpi", type=int, default=80, help="resolution (default 80: about 1 MB)")
    ap.add_argument("--max-frames", type=int, default=60,
                    help="at most this many frames, evenly spread (default 60)")
    ap.add_argument("--last-cycle", action="store_true",
                    help="the frames of the run's last contraction cycle only")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    if a.fps <= 0 or a.dpi <= 0 or a.max_frames < 1:
        ap.error("--fps and --dpi must be > 0 and --max-frames >= 1")
    rec, scene = run_inputs(a.out)   # the animation needs the scene's types
    dt = float(rec["dt"]) if "dt" in rec else None
    since = None
    if a.last_cycle:
        if dt is None:
            raise UserError(f"{a.out}/valve_run.txt gives no dt: --last-cycle needs the "
                            f"frames' times")
        t_end = float(rec.get("total", rec.get("time", 0.0)))
        since = t_end - run_period(rec, scene)
    path = animate(a.out, a.gif, a.fps, a.dpi, a.max_frames, scene, dt, a.quiet, since)
    print(f"valve_animation: wrote {path} ({os.path.getsize(path) / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main, "analysis.valve_animation"))
