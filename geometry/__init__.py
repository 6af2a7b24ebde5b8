"""The valve scene: its generator, its contract and its loader (see geometry/README.md).

`python3 -m geometry.valve` builds the paper's two-valve periodic vein (Baksamawi et al.
2021, section 2.2, Table 1) and writes the scene folder (build/valve/PRESET-sSEED by
default): data file, LAMMPS variables, metadata and preview:

    /usr/bin/python3 -m geometry.valve --preset small --seed 1

In Python: `from geometry import build, params, scene` and
`build.build(params.default_params("tiny"))` (in memory), `scene.load(folder)` (a folder
written before), `scene.ensure("tiny", 1)` (the default folder, generated when missing).
(Nothing is imported here, so that `python3 -m geometry.valve` runs the module cleanly.)
"""
