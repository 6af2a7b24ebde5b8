"""Geometry generators of the dmpvalve scenes (see geometry/README.md).

`geometry.valve` builds the paper's two-valve periodic vein (Baksamawi et al. 2021,
section 2.2, Table 1) and writes its LAMMPS data file, variable file, metadata and preview:

    /usr/bin/python3 -m geometry.valve --preset small --out build/valve/small

In Python: `from geometry import valve; scene = valve.build(valve.default_params("tiny"))`.
(Nothing is imported here, so that `python3 -m geometry.valve` runs the module cleanly.)
"""
