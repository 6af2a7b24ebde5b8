"""Plot SPH velocity profiles of a channel deck against the analytic start-up solution.

  /usr/bin/python3 -m analysis.plot_channel poiseuille results/poiseuille --res 10 20 40

reads OUT/<flow>_res<R>_t<T>.dump, writes OUT/<flow>_profiles.png and
OUT/<flow>_errors.csv (relative L2 error of vx per resolution and time).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis.validate import (TSTARS, analytic, channel_arguments, channel_errors,  # noqa: E402
                               dump_path)
from analysis.cli import run_main  # noqa: E402
from analysis.dumps import read_dump  # noqa: E402


def plot(flow, out, resolutions, L, nu, drive):
    fig, axes = plt.subplots(1, len(resolutions), figsize=(4.2 * len(resolutions), 4),
                             sharey=True, squeeze=False)
    yy = np.linspace(0.0, L, 200)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    rows = []
    for ax, res in zip(axes[0], resolutions):
        errs = channel_errors(flow, out, res, L, nu, drive)
        for c, ts in zip(colors, TSTARS):
            d = read_dump(dump_path(out, flow, res, ts))
            t = ts * L**2 / nu
            ax.plot(analytic(flow, yy, t, L, nu, drive), yy / L, "-", color=c, lw=1.2,
                    label=f"series, $\\nu t/L^2$={ts:g}")
            # one marker per particle row: average over the columns
            _, inv = np.unique(np.floor(d["y"] / (L / res)).astype(int), return_inverse=True)
            ym = np.bincount(inv, d["y"]) / np.bincount(inv)
            um = np.bincount(inv, d["vx"]) / np.bincount(inv)
            ax.plot(um, ym / L, "o", ms=3, color=c, label=f"dmp/sph (err {errs[ts]:.2%})")
            rows.append({"flow": flow, "res": res, "tstar": ts, "rel_l2": errs[ts]})
        ax.set_title(f"{flow}, L/dx = {res}")
        ax.set_xlabel("u [m/s]")
        ax.legend(fontsize=7, loc="lower right")
    axes[0][0].set_ylabel("y / L")
    fig.tight_layout()
    png = os.path.join(out, f"{flow}_profiles.png")
    fig.savefig(png, dpi=130)
    plt.close(fig)
    with open(os.path.join(out, f"{flow}_errors.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["flow", "res", "tstar", "rel_l2"])
        w.writeheader()
        w.writerows(rows)
    return png, rows


def main(argv=None):
    ap, finish = channel_arguments(__doc__.splitlines()[0])
    a = finish(ap.parse_args(argv))
    png, rows = plot(a.flow, a.out, a.res, a.L, a.nu, a.drive)
    for r in rows:
        print(f"{r['flow']} res={r['res']} nu*t/L^2={r['tstar']:g} rel_L2={r['rel_l2']:.4%}")
    print(f"wrote {png}")


if __name__ == "__main__":
    sys.exit(run_main(main, "analysis.plot_channel"))
