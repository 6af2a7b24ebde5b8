"""The checkout's base: where its parts are (`dmpvalve.paths`) and the one way to run
LAMMPS (`dmpvalve.lmp`). It imports none of the checkout's other packages; `geometry`
(the scene), `analysis` (post-processing, the sweep, the cluster job) and `bench`
(benchmarks) build on it, and geometry on nothing else of the checkout.
"""
