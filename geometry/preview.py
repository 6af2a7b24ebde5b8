"""The preview of a valve scene (valve.png): the whole period and each valve, by type."""
import numpy as np

from geometry.build import derived
from geometry.contract import T_ANCHOR, T_FIXED, T_FLEX, T_FLUID, T_LEAF, T_STICKY, TYPE_NAMES


def write_png(sc, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    lay, dx = sc.lay, sc.lay["dx"]
    colors = {T_FLUID: "#9ecae1", T_STICKY: "#d62728", T_FIXED: "#404040", T_FLEX: "#2ca02c",
              T_LEAF: "#ff7f0e", T_ANCHOR: "#9467bd"}
    fig = plt.figure(figsize=(16, 7.5))
    gs = fig.add_gridspec(2, 2, height_ratios=[1, 2.2], hspace=0.55)
    ax_full = fig.add_subplot(gs[0, :])
    axes = [ax_full, fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[1, 1])]
    h = lay["ybox"]
    views = [(0.0, lay["Lx"]),
             *[(lay["xs"][k] - 4e-3, lay["xtip"][k] + 6e-3) for k in range(2)]]
    from matplotlib.lines import Line2D
    for ax, (x0, x1), title in zip(axes, views, ["whole period (x periodic)", "valve 1", "valve 2"]):
        width_in = ax.get_position().width * fig.get_figwidth()
        d_pt = 0.8 * 72.0 * width_in * dx / (x1 - x0)      # marker diameter ~ dx, in points
        sel = (sc.x >= x0 - dx) & (sc.x <= x1 + dx)
        for t in (T_FLUID, T_STICKY, T_FIXED, T_FLEX, T_LEAF, T_ANCHOR):
            m = sel & (sc.type == t)
            dmin = 0.3 if t in (T_FLUID, T_STICKY) else 1.2     # keep the solids visible
            ax.scatter(sc.x[m] * 1e3, sc.y[m] * 1e3, s=max(d_pt, dmin) ** 2, c=colors[t],
                       linewidths=0, rasterized=True)
        if ax is not ax_full:
            for poly in sc.near_leaflet.values():
                pp = np.asarray(poly) * 1e3
                ax.plot(np.append(pp[:, 0], pp[0, 0]), np.append(pp[:, 1], pp[0, 1]), "k--", lw=0.8)
        ax.set_xlim(x0 * 1e3, x1 * 1e3)
        ax.set_ylim(-h * 1e3, h * 1e3)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
        ax.set_title(title, fontsize=10)
    for k in range(2):
        ax_full.axvline(lay["xtip"][k] * 1e3, color="k", lw=0.5, ls=":")
    ax_full.axvline(derived(sc)["xflow"] * 1e3, color="b", lw=0.5, ls=":")
    handles = [Line2D([], [], ls="", marker="o", ms=6, color=colors[t],
                      label=f"{t} {TYPE_NAMES[t]} ({int(np.sum(sc.type == t))})") for t in colors]
    handles.append(Line2D([], [], ls="--", color="k", lw=0.8, label="near-leaflet region"))
    ax_full.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=7,
                   fontsize=8, frameon=False)
    fig.suptitle(f"dmpvalve valve scene, preset {sc.params['preset']}: dx = {dx * 1e3:g} mm, "
                 f"{sc.natoms} particles, {len(sc.bonds)} bonds; dotted: valve tips, flow section")
    fig.savefig(path, dpi=120)
    plt.close(fig)
