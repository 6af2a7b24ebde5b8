"""The copies of the dmp/sph pair loop compiled for newer instruction sets (`pair_style dmp/sph
... simd baseline|avx2|avx512`) give the forces and density rates of the baseline copy to
round-off, on the SPH box of sph_box.py (mirror walls, one h and mu: the uniform loop) and on
a variant with plain walls, a second viscosity (the per-pair loop) and newton off; the log
names the copy that ran, `simd auto` takes the fastest the CPU runs and no keyword the baseline
(bit-identical with builds before the keyword); a bad simd value stops with its message."""
import numpy as np
import pytest

from analysis.dumps import read_dump
from conftest import run_lmp
from sph_box import FIXES, SETUP


def _cpu_flags():
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


FLAGS = _cpu_flags()
HAS_AVX2 = {"avx2", "fma"} <= FLAGS
HAS_AVX512 = HAS_AVX2 and {"avx512f", "avx512vl", "avx512dq"} <= FLAGS
FAST_PATHS = [p for p, ok in (("avx2", HAS_AVX2), ("avx512", HAS_AVX512)) if ok]

DUMP = ("write_dump all custom {path} id x y vx vy fx fy d_rho d_drho modify sort id "
        "format float %.17g\n")

# mirror walls, one coefficient line (the uniform loop), newton on
MIRROR_BOX = SETUP + FIXES
# plain walls, a second viscosity for the obstacle (the per-pair loop), newton off
PERTYPE_BOX = ("newton off\n" + SETUP.replace("noslip mirror", "noslip plain") +
               "pair_coeff 2 2 1056 10 0.0050 2.5e-4\npair_coeff 1 2 1056 10 0.0042 2.5e-4\n"
               + FIXES)
BOXES = {"mirror_uniform": (MIRROR_BOX, "mirror"), "plain_pertype_newtonoff": (PERTYPE_BOX, "plain")}


def _run_path(tmp_path, box, noslip, path, steps=20):
    """One lmp run with the given copy of the loop: the dump after the setup force call
    (run 0) and after `steps` steps; returns both and the run's output."""
    deck = tmp_path / f"{path}.in"
    d0, d1 = tmp_path / f"{path}_0.dump", tmp_path / f"{path}_1.dump"
    deck.write_text(box + f"pair_style dmp/sph noslip {noslip} simd {path}\n"
                    "run 0\n" + DUMP.format(path=d0) + f"run {steps}\n" + DUMP.format(path=d1))
    res = run_lmp(str(deck), timeout=300)
    return read_dump(d0), read_dump(d1), res.stdout


def _max_rel(a, b):
    """max |a - b| over the largest |a| of the column (forces near zero have no relative
    precision of their own)."""
    scale = np.max(np.abs(a))
    assert scale > 0.0
    return np.max(np.abs(a - b)) / scale


@pytest.fixture(scope="module", params=sorted(BOXES))
def runs(request, plugin_built, tmp_path_factory):
    box, noslip = BOXES[request.param]
    tmp = tmp_path_factory.mktemp(request.param)
    return {p: _run_path(tmp, box, noslip, p) for p in ["baseline"] + FAST_PATHS}


@pytest.mark.skipif(not HAS_AVX2, reason="this CPU has no AVX2/FMA: only the baseline loop runs")
@pytest.mark.parametrize("path", ["avx2", "avx512"])
def test_fast_path_matches_baseline(runs, path):
    if path not in runs:
        pytest.skip(f"this CPU cannot run simd {path}")
    base0, base1, _ = runs["baseline"]
    fast0, fast1, out = runs[path]
    assert f"pair loop compiled for {path} (simd {path}" in out
    assert np.array_equal(base0["id"], fast0["id"])
    # one force call: forces and density rates to round-off
    for col in ("fx", "fy", "d_drho"):
        assert _max_rel(base0[col], fast0[col]) < 1e-12, col
    # the fast path really differs from the baseline somewhere (FMA rounds once where the
    # baseline rounds twice): otherwise the comparison would not show that it ran
    assert any(not np.array_equal(base0[c], fast0[c]) for c in ("fx", "fy", "d_drho"))
    # 20 steps on: the trajectories stay together to round-off
    for col in ("x", "y", "vx", "vy", "d_rho"):
        assert _max_rel(base1[col], fast1[col]) < 1e-10, col
    for col in ("fx", "fy", "d_drho"):
        assert _max_rel(base1[col], fast1[col]) < 1e-9, col


@pytest.mark.parametrize("simd", ["auto", None])
def test_auto_takes_the_fastest_path_the_cpu_runs(plugin_built, tmp_path, simd):
    """'simd auto' and no keyword (the default is auto) both take the fastest copy."""
    deck = tmp_path / "auto.in"
    line = f"pair_style dmp/sph noslip mirror simd {simd}\n" if simd else ""
    # two runs, one log line: it is printed once per pair_style line
    deck.write_text(MIRROR_BOX + line + "run 0\nrun 0\n")
    out = run_lmp(str(deck), timeout=120).stdout
    best = "avx512" if HAS_AVX512 else ("avx2" if HAS_AVX2 else "baseline")
    assert out.count("pair loop compiled for") == 1, out[-2000:]
    assert f"pair loop compiled for {best} (simd auto" in out, out[-2000:]


def test_baseline_is_one_keyword_away(plugin_built, tmp_path):
    deck = tmp_path / "baseline.in"
    deck.write_text(MIRROR_BOX + "pair_style dmp/sph noslip mirror simd baseline\nrun 0\n")
    out = run_lmp(str(deck), timeout=120).stdout
    assert "pair loop compiled for baseline (simd baseline" in out, out[-2000:]


@pytest.mark.parametrize("line, expect", [
    ("pair_style dmp/sph noslip mirror simd sse9",
     "pair_style dmp/sph: simd value 'sse9' is not 'auto', 'baseline', 'avx2' or 'avx512'"),
    ("pair_style dmp/sph noslip mirror simd", "keyword 'simd' needs a value"),
    ("pair_style dmp/sph fast", "unknown keyword 'fast'; the keywords are 'noslip "
     "plain|mirror', 'simd auto|baseline|avx2|avx512', 'prune FRACTION|no' and 'core "
     "FRACTION|no'"),
])
def test_bad_simd_keyword_stops(plugin_built, tmp_path, line, expect):
    deck = tmp_path / "bad.in"
    deck.write_text(MIRROR_BOX + line + "\nrun 0\n")
    res = run_lmp(str(deck), check=False, timeout=120)
    out = res.stdout + res.stderr
    assert res.returncode != 0 and expect in out, out[-2000:]
    assert "Loop time" not in out
