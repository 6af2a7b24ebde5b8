"""Functions that LAMMPS decks call through the python command.

LAMMPS runs this file in its embedded interpreter, which knows nothing of the checkout:
each function gets the checkout (the deck's ${dmp_root}) and, through _checkout(), imports
the checkout's own packages from there (an import finder for those package names only;
nothing else is made importable and sys.path is left as it is), then hands over to them.
"""
import importlib.abc
import importlib.machinery
import sys

PACKAGES = ("dmpvalve", "analysis", "geometry")


class _CheckoutFinder(importlib.abc.MetaPathFinder):
    """Finds the checkout's top-level packages (PACKAGES) in one folder."""

    def __init__(self, root):
        self.root = root

    def find_spec(self, name, path=None, target=None):
        if path is None and name in PACKAGES:
            return importlib.machinery.PathFinder.find_spec(name, [self.root])
        return None


def _checkout(root):
    """Makes the packages of the checkout at root importable (once)."""
    if not any(isinstance(f, _CheckoutFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _CheckoutFinder(root))


def channel_summary(root, flow, out, res, L, nu, drive):
    _checkout(root)
    from analysis.validate import channel_summary as summary
    return summary(flow, out, res, L, nu, drive)


def hydrostatic_summary(root, dump, res, rho0, c0, g, H, dx):
    _checkout(root)
    from analysis.validate import hydrostatic_summary as summary
    return summary(dump, res, rho0, c0, g, H, dx)


def cantilever_summary(root, trace, defl, defl_ref, omega_ref):
    _checkout(root)
    from analysis.validate import cantilever_summary as summary
    return summary(trace, defl, defl_ref, omega_ref)


def fsi_box_summary(root, dump, nb):
    _checkout(root)
    from analysis.validate import crossings_summary
    return crossings_summary(dump, nb)


def largest_cluster(root, dump):
    _checkout(root)
    from analysis.dumps import read_dump
    import numpy as np
    ids = read_dump(dump)["c_clus"].astype(int)
    return int(np.bincount(ids).max())


def adhered_count(root, dump, cutoff, sticky_type=2, solid_type=3):
    """Sticky particles within cutoff of any solid particle, in the agglomeration box's
    types (examples/agglomeration_box: 2 sticky, 3 the solid)."""
    _checkout(root)
    from scipy.spatial import cKDTree
    import numpy as np
    from analysis.dumps import read_dump
    d = read_dump(dump)
    xy = np.column_stack([d["x"], d["y"]])
    solid = cKDTree(xy[d["type"] == solid_type])
    dist, _ = solid.query(xy[d["type"] == sticky_type], distance_upper_bound=cutoff)
    return int(np.count_nonzero(np.isfinite(dist)))
