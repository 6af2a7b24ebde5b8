"""Settings of the valve deck against each other, each over its sticky draws, on every
observable: a change of the model (the time step, c0, sub-cycling) is judged on the flow, the
valves and the agglomerates against the realisation noise (doc/performance.md, "Sub-cycling
only where it pays").

  /usr/bin/python3 -m bench.valve_compare --ref respa4 \\
      --run respa4=DIR1 --run respa4=DIR2 --run verlet=DIR3 --run verlet=DIR4 \\
      [--times 1 1.5 3] [--out DIR] [--save DIR]
  /usr/bin/python3 -m bench.valve_compare --ref respa4 --saved DIR [--out DIR]

Each --run NAME=FOLDER is one finished valve run: its valve_thermo.txt and valve_run.txt
and, for the agglomerates, the valve_agglomerates.csv and valve_summary.csv of
`python3 -m analysis.valve_plots FOLDER` (run first where they are missing). Runs of one
NAME are draws of one setting (other seeds). Where a run kept its dumps, the field speed
(analysis.field_speed, through analysis.valve_cycles' per-frame series) and the fluid's
density deviation (analysis.density_deviation) join the observables (their per-frame series
are written into the run folder, valve_frames.csv and valve_density.csv, and read from there
where the dumps are gone). --save DIR copies each run's small
series into DIR/NAME-K, and --saved DIR redoes the table from them without the runs. Per
setting, every observable's mean over its
draws and their spread (largest minus smallest); against --ref, the difference of the means
and the noise it is judged by: the larger of the two settings' spreads (so at least two
draws of one of them are needed). Writes compare.csv and compare.md into --out; the table is
printed either way.
"""
import argparse
import csv
import os
import shutil
import sys

import numpy as np

from analysis import density_deviation, valve_cycles
from analysis.cli import pair_option, write_rows
from analysis.run_record import read_run_record, run_period
from analysis.valve_plots import flow_figures, read_series

# (key, what, scale, unit) of the table's columns
OBSERVABLES = [
    ("vmax_median", "median of the largest speed", 1.0, "m/s"),
    ("vmax", "largest speed", 1.0, "m/s"),
    ("net_flow_per_cycle", "net flow per cycle", 1e6, "mm^2"),
    ("backflow_fraction", "backflow", 1.0, ""),
    ("gap1_min", "valve 1 gap, min", 1e3, "mm"),
    ("gap1_max", "valve 1 gap, max", 1e3, "mm"),
    ("gap2_min", "valve 2 gap, min", 1e3, "mm"),
    ("gap2_max", "valve 2 gap, max", 1e3, "mm"),
]
# from the dumps (analysis.field_speed, analysis.density_deviation), where the run has them
DUMP_OBSERVABLES = [
    ("field_speed_max", "largest field speed (2 mm cells)", 1.0, "m/s"),
    ("field_speed_median", "median of the field speed", 1.0, "m/s"),
    ("valve_particle_speed_max", "largest particle speed in the valves", 1.0, "m/s"),
    ("density_dev_max", "largest |rho/rho0 - 1|", 1.0, ""),
    ("density_rms_max", "largest RMS of rho/rho0 - 1", 1.0, ""),
]
SUMMARY_AGG = [("agglomerates_final_mean_near", "mean size near the leaflets, end"),
               ("agglomerates_final_mean_far", "mean size away from them, end")]


# the per-frame series the dump observables come from, kept in the run folder so that a
# table can be redone from saved series without the dumps (--save): the field and particle
# speeds of analysis.valve_cycles' frames, and the density deviation
DENSITY_CSV = "valve_density.csv"
SAVED = ("valve_thermo.txt", "valve_run.txt", "valve_summary.csv", "valve_agglomerates.csv",
         valve_cycles.FRAMES, DENSITY_CSV)


def dump_series(folder, rec):
    """(frames, density rows) of a run: from its dumps where it has them (and then written
    beside them, as analysis.valve_cycles does), else from the saved CSVs; (None, None)
    when it has neither."""
    density = os.path.join(folder, DENSITY_CSV)
    dumps = all(os.path.isfile(os.path.join(folder, f)) for f in ("valve.dump", "valve_sph.dump"))
    if not dumps and not all(os.path.isfile(p) for p in
                             (os.path.join(folder, valve_cycles.FRAMES), density)):
        return None, None
    scene = valve_cycles.run_scene_or_default(rec, folder)
    frames = valve_cycles.frames(folder, scene, float(rec["dt"]))
    if dumps:
        density_deviation.write_csv(density_deviation.run_series(folder), density)
    return frames, np.genfromtxt(density, delimiter=",", names=True)


def dump_observables(folder, rec):
    """The field speed and the density deviation over the run's frames ({} without them)."""
    frames, dens = dump_series(folder, rec)
    if frames is None:
        return {}
    fs = frames["field_speed"]
    return {"field_speed_max": float(fs.max()), "field_speed_median": float(np.median(fs)),
            "valve_particle_speed_max": float(np.max(frames["particle_speed"])),
            "density_dev_max": float(np.max(dens["largest"])),
            "density_rms_max": float(np.max(dens["rms"]))}


def save_series(runs, save):
    """Copies each run's small series (SAVED) into save/NAME-K (K its draw), so that
    --from-saved redoes the table without the runs."""
    seen = {}
    for name, folder in runs:
        seen[name] = seen.get(name, 0) + 1
        dest = os.path.join(save, f"{name}-{seen[name]}")
        os.makedirs(dest, exist_ok=True)
        for f in SAVED:
            if os.path.isfile(os.path.join(folder, f)):
                shutil.copyfile(os.path.join(folder, f), os.path.join(dest, f))


def observables(folder, times):
    """One run's observables: the flow and the valves from its thermo series, the mean
    agglomerate size at `times` and near / away from the leaflets at its end."""
    if not os.path.isfile(os.path.join(folder, "valve_thermo.txt")):
        raise SystemExit(f"valve_compare: {folder} holds no valve_thermo.txt (not a valve run)")
    rec = read_run_record(folder)
    s = read_series(folder)
    out = flow_figures(s, run_period(rec))
    out["vmax_median"] = float(np.median(s["vmax"]))
    out.update(dump_observables(folder, rec))
    agg = os.path.join(folder, "valve_agglomerates.csv")
    if os.path.isfile(agg):
        a = np.genfromtxt(agg, delimiter=",", names=True)
        for t in times:
            if a["time"][0] <= t <= a["time"][-1] * (1 + 1e-9):
                out[f"agg_{t:g}"] = float(np.interp(t, a["time"], a["mean_size"]))
    summ = os.path.join(folder, "valve_summary.csv")
    if os.path.isfile(summ):
        with open(summ) as fh:
            vals = dict(r for r in csv.reader(fh) if len(r) == 2)
        for key, _ in SUMMARY_AGG:
            if key in vals:
                out[key] = float(vals[key])
    return out


def columns(times):
    cols = [(k, what, scale, unit) for k, what, scale, unit in OBSERVABLES + DUMP_OBSERVABLES]
    cols += [(f"agg_{t:g}", f"mean agglomerate size at {t:g} s", 1.0, "") for t in times]
    cols += [(k, what, 1.0, "") for k, what in SUMMARY_AGG]
    return cols


def compare(runs, ref, times):
    """runs: [(name, folder)] -> rows, one per setting and observable."""
    by = {}
    for name, folder in runs:
        by.setdefault(name, []).append(observables(folder, times))
    if ref not in by:
        raise SystemExit(f"valve_compare: the reference {ref!r} is none of the --run names "
                         f"{sorted(by)}")
    rows = []
    for key, what, scale, unit in columns(times):
        def stats(draws):
            v = np.array([d[key] for d in draws if key in d]) * scale
            return (float(v.mean()), float(v.max() - v.min()) if len(v) > 1 else None,
                    len(v)) if len(v) else (None, None, 0)
        m_ref, s_ref, n_ref = stats(by[ref])
        for name, draws in by.items():
            m, s, n = stats(draws)
            if m is None:
                continue
            spreads = [x for x in (s, s_ref) if x is not None]
            noise = max(spreads) if spreads else None
            diff = None if (m_ref is None or name == ref) else m - m_ref
            rows.append(dict(observable=key, what=what, unit=unit, setting=name, draws=n,
                             mean=m, spread=s, diff=diff,
                             rel_diff=(diff / m_ref if diff is not None and m_ref else None),
                             noise=noise if name != ref else s,
                             within_noise=(None if diff is None or noise is None
                                           else abs(diff) <= noise)))
    return rows


def fmt(v, spec=".4g"):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    return format(v, spec)


def markdown(rows, ref):
    names = list(dict.fromkeys(r["setting"] for r in rows))
    others = [n for n in names if n != ref]
    head = (["observable", f"{ref} (mean, spread)"] +
            [f"{n} (mean, spread)" for n in others] +
            [f"{n} - {ref} (within noise)" for n in others])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for key in dict.fromkeys(r["observable"] for r in rows):
        rs = {r["setting"]: r for r in rows if r["observable"] == key}
        first = next(iter(rs.values()))
        label = first["what"] + (f" ({first['unit']})" if first["unit"] else "")

        def cell(n):
            r = rs.get(n)
            return "" if r is None else f"{fmt(r['mean'])} ({fmt(r['spread'], '.2g')})"

        def dcell(n):
            r = rs.get(n)
            if r is None or r["diff"] is None:
                return ""
            rel = f", {100 * r['rel_diff']:+.0f}%" if r["rel_diff"] is not None else ""
            return f"{fmt(r['diff'], '+.3g')}{rel} ({fmt(r['within_noise'])})"

        lines.append("| " + " | ".join([label, cell(ref)] + [cell(n) for n in others] +
                                       [dcell(n) for n in others]) + " |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--run", type=pair_option("--run", "NAME=FOLDER"), action="append", default=[],
                    metavar="NAME=FOLDER", help="a finished valve run of setting NAME")
    ap.add_argument("--save", metavar="DIR",
                    help="copy each run's series into DIR/NAME-K (K: its draw), for --saved")
    ap.add_argument("--saved", metavar="DIR",
                    help="take the runs from DIR/NAME-K, as --save wrote them (no dumps needed)")
    ap.add_argument("--ref", required=True, help="the setting the others are compared with")
    ap.add_argument("--times", type=float, nargs="+", default=[1.0, 1.5, 3.0],
                    help="times (s) of the mean agglomerate size [1 1.5 3]")
    ap.add_argument("--out", help="folder for compare.csv and compare.md")
    a = ap.parse_args(argv)
    if a.saved:
        if not os.path.isdir(a.saved):
            ap.error(f"--saved {a.saved}: no such folder")
        a.run += [(d.rsplit("-", 1)[0], os.path.join(a.saved, d))
                  for d in sorted(os.listdir(a.saved))
                  if os.path.isfile(os.path.join(a.saved, d, "valve_thermo.txt"))]
    if not a.run:
        ap.error("give the runs: --run NAME=FOLDER (at least two draws of one setting) or "
                 "--saved DIR")
    try:
        rows = compare(a.run, a.ref, a.times)
    except (ValueError, OSError) as e:
        raise SystemExit(f"valve_compare: {e}") from None
    if a.save:
        bad = sorted({n for n, _ in a.run if "/" in n or n in ("", ".", "..")})
        if bad:
            ap.error(f"--save names a folder after each setting: {bad} cannot be one; "
                     f"give the settings names without '/' (dt_2, not dt/2)")
        save_series(a.run, a.save)
    text = markdown(rows, a.ref)
    if a.out:
        os.makedirs(a.out, exist_ok=True)
        write_rows(os.path.join(a.out, "compare.csv"), rows)
        with open(os.path.join(a.out, "compare.md"), "w") as fh:
            fh.write(text + "\n")
    print(text)
    return rows


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
