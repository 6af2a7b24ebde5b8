"""Functions that LAMMPS decks call through the python command.

LAMMPS executes this file in its embedded interpreter; each function puts the
dmpvalve folder on sys.path and hands over to the analysis modules.
"""
import sys


def _on_path(root):
    """Puts the dmpvalve folder first on sys.path so 'analysis' and 'geometry' import."""
    if root not in sys.path:
        sys.path.insert(0, root)


def channel_summary(root, flow, out, res, L, nu, drive):
    _on_path(root)
    from analysis.validate import channel_summary as summary
    return summary(flow, out, res, L, nu, drive)


def hydrostatic_summary(root, dump, res, rho0, c0, g, H, dx):
    _on_path(root)
    from analysis.validate import hydrostatic_summary as summary
    return summary(dump, res, rho0, c0, g, H, dx)


def cantilever_summary(root, trace, defl, defl_ref, omega_ref):
    _on_path(root)
    from analysis.validate import cantilever_summary as summary
    return summary(trace, defl, defl_ref, omega_ref)


def fsi_box_summary(root, dump, nb):
    _on_path(root)
    from analysis.validate import crossings_summary
    return crossings_summary(dump, nb)


def largest_cluster(root, dump):
    _on_path(root)
    from analysis.validate import read_dump
    import numpy as np
    ids = read_dump(dump)["c_clus"].astype(int)
    return int(np.bincount(ids).max())


def adhered_count(root, dump, cutoff):
    """Sticky particles (type 2) within cutoff of any solid particle (type 3)."""
    _on_path(root)
    from scipy.spatial import cKDTree
    import numpy as np
    from analysis.validate import read_dump
    d = read_dump(dump)
    xy = np.column_stack([d["x"], d["y"]])
    solid = cKDTree(xy[d["type"] == 3])
    dist, _ = solid.query(xy[d["type"] == 2], distance_upper_bound=cutoff)
    return int(np.count_nonzero(np.isfinite(dist)))
