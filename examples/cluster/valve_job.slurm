#!/bin/bash
# dmpvalve: a long valve run on a batch system (Slurm), in restartable pieces.
#
#   sbatch examples/cluster/valve_job.slurm                      (edit the lines below)
#   sbatch --export=ALL,DMPVALVE_VARS="preset=paper eps=1e-7" examples/cluster/valve_job.slurm
#   bash examples/cluster/valve_job.slurm                        (no Slurm: plain mpirun)
#
# It builds nothing: build the plugin once on the login node against the cluster's LAMMPS
# (doc/loader.md, "Building against another LAMMPS tree"), and generate the scene there too
# (/usr/bin/python3 -m geometry.valve --preset paper --seed 1 --out build/valve/paper-s1).
# analysis.valve_job runs inputs/valve.in in pieces, stops before the wall time runs out
# (exit 3), and this script then submits itself again, after this job, to go on; a job
# that was killed (node failure, scancel, over time) goes on from its last finished piece
# when submitted again. The last piece ends with the figures (analysis.valve_plots).
#SBATCH --job-name=dmpvalve
#SBATCH --nodes=1
#SBATCH --ntasks=64
#SBATCH --time=24:00:00
#SBATCH --output=dmpvalve-%j.out

# what to run; each can be given in the environment instead (sbatch --export=ALL,NAME=...)
: "${DMPVALVE_ROOT:=${SLURM_SUBMIT_DIR:-$PWD}}"          # the dmpvalve checkout, built
: "${DMPVALVE_OUT:=$DMPVALVE_ROOT/results/valve-job}"     # one run per folder
: "${DMPVALVE_TIME:=15}"                                 # simulated seconds (5 cycles)
: "${DMPVALVE_PIECE:=0.25}"                              # simulated seconds per piece
: "${DMPVALVE_VARS:=preset=paper eps=1e-6}"              # -var options of inputs/valve.in
: "${DMPVALVE_LMP:=lmp}"                                 # the LAMMPS binary
: "${DMPVALVE_PLUGIN:=$DMPVALVE_ROOT/build/dmpvalveplugin.so}"
: "${DMPVALVE_PYTHON:=python3}"                          # with numpy, scipy, matplotlib
: "${DMPVALVE_MARGIN:=300}"                              # seconds kept free at the end
: "${DMPVALVE_MAX_JOBS:=20}"                             # resubmissions at most
: "${DMPVALVE_JOB_COUNT:=1}"
if [ -n "${SLURM_JOB_ID:-}" ]; then
  : "${DMPVALVE_MPIRUN:=srun}"
  : "${DMPVALVE_NP:=${SLURM_NTASKS:-1}}"
else
  : "${DMPVALVE_MPIRUN:=mpirun}"
  : "${DMPVALVE_NP:=$(nproc)}"
fi
set -uo pipefail

die() { echo "valve_job.slurm: $*" >&2; exit 2; }
[ -f "$DMPVALVE_ROOT/inputs/valve.in" ] || die "no dmpvalve checkout at DMPVALVE_ROOT=$DMPVALVE_ROOT"
[ -f "$DMPVALVE_PLUGIN" ] || die "no plugin $DMPVALVE_PLUGIN: build it on the login node first (make build, or cmake -DLAMMPS_SOURCE_DIR=...; README)"
command -v "$DMPVALVE_LMP" >/dev/null || die "LAMMPS binary '$DMPVALVE_LMP' not found: module load lammps, or set DMPVALVE_LMP"

# seconds this job has left, from Slurm ([d-]hh:mm:ss, mm:ss or UNLIMITED)
walltime_left() {
  local left d=0 h=0 m=0 s=0
  left=$(squeue -h -j "$SLURM_JOB_ID" -o %L 2>/dev/null) || return 1
  case "$left" in ''|UNLIMITED|NOT_SET|INVALID) return 1 ;; esac
  if [[ "$left" == *-* ]]; then d=${left%%-*}; left=${left#*-}; fi
  IFS=: read -r -a f <<<"$left"
  case ${#f[@]} in
    3) h=${f[0]}; m=${f[1]}; s=${f[2]} ;;
    2) m=${f[0]}; s=${f[1]} ;;
    1) s=${f[0]} ;;
  esac
  echo $(( 10#$d * 86400 + 10#$h * 3600 + 10#$m * 60 + 10#$s ))
}

args=(--out "$DMPVALVE_OUT" --time "$DMPVALVE_TIME" --piece "$DMPVALVE_PIECE"
      --np "$DMPVALVE_NP" --mpirun "$DMPVALVE_MPIRUN" --lmp "$DMPVALVE_LMP" --margin "$DMPVALVE_MARGIN"
      --var "dmp_plugin=$DMPVALVE_PLUGIN")
for kv in $DMPVALVE_VARS; do args+=(--var "$kv"); done
if [ -n "${SLURM_JOB_ID:-}" ] && left=$(walltime_left); then args+=(--walltime "$left"); fi

mkdir -p "$DMPVALVE_OUT"
cd "$DMPVALVE_ROOT" || die "cannot cd to $DMPVALVE_ROOT"
"$DMPVALVE_PYTHON" -m analysis.valve_job "${args[@]}"
rc=$?
if [ "$rc" -eq 3 ] && [ -n "${SLURM_JOB_ID:-}" ]; then
  if [ "$DMPVALVE_JOB_COUNT" -ge "$DMPVALVE_MAX_JOBS" ]; then
    die "not finished after $DMPVALVE_JOB_COUNT jobs (DMPVALVE_MAX_JOBS); submit again to go on"
  fi
  script="${DMPVALVE_JOB_SCRIPT:-$DMPVALVE_ROOT/examples/cluster/valve_job.slurm}"
  echo "valve_job.slurm: wall time nearly spent; submitting $script again after job $SLURM_JOB_ID"
  DMPVALVE_JOB_COUNT=$((DMPVALVE_JOB_COUNT + 1)) \
  DMPVALVE_ROOT="$DMPVALVE_ROOT" DMPVALVE_OUT="$DMPVALVE_OUT" DMPVALVE_TIME="$DMPVALVE_TIME" \
  DMPVALVE_PIECE="$DMPVALVE_PIECE" DMPVALVE_VARS="$DMPVALVE_VARS" DMPVALVE_LMP="$DMPVALVE_LMP" \
  DMPVALVE_PLUGIN="$DMPVALVE_PLUGIN" DMPVALVE_PYTHON="$DMPVALVE_PYTHON" DMPVALVE_MARGIN="$DMPVALVE_MARGIN" \
    sbatch --export=ALL --dependency="afterany:$SLURM_JOB_ID" "$script" || die "sbatch failed"
  exit 0
fi
exit "$rc"
