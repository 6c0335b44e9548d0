#!/usr/bin/env bash
# Side by side with two peers on one scene, measured in one run of this script on one machine:
# PySPH's 2D elastic–plastic Taylor bar (its example examples/solid_mech/taylor_bar.py, as shipped
# in the `pysph` package), the same bar in LAMMPS' Smooth Mach Dynamics package (total-Lagrangian
# SPH, benches/lammps/taylor_bar.lmp) and in coldspray (studies/taylor-bar-pysph.toml): same
# particles, kernel support 4 Δp (LAMMPS also at its examples' 2.01 Δp), end time 25 µs, perfect
# plasticity Y = 600 MPa. Serial and on 2 threads (PySPH: OpenMP; LAMMPS: 2 MPI ranks), ROUNDS
# rounds alternating the codes (PySPH's runs take minutes: PYSPH_ROUNDS, default 1). Writes
# particle-steps/s, wall time to 25 µs (best and median) and the final bar length of each to
# $OUT/peers_side_by_side.json (default OUT=reports/bench) and prints the table.
#
# Not part of the test suite: it installs PySPH and LAMMPS (the unofficial PyPI wheel
# lammps[mpi]==2025.7.22.4.0, which brings MPICH and has the MACHDYN package) into virtual
# environments under ~/.cache/coldspray (no peer code is kept in this repository), builds the
# preloaded shim benches/lammps/minimum_image_shim.cpp there, and takes ~15 minutes.
#
#   bash benches/peers_taylor_bar.sh [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-3}
PYSPH_ROUNDS=${PYSPH_ROUNDS:-1}
OUT=${OUT:-reports/bench}
CACHE=$HOME/.cache/coldspray
VENV=${PYSPH_VENV:-$CACHE/pysph-venv}
LVENV=${LAMMPS_VENV:-$CACHE/lammps-venv}
WORK=${PEERS_WORK:-$CACHE/peers-work}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$CACHE/target}
mkdir -p "$OUT" "$WORK"

if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c "import pysph" 2>/dev/null; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q numpy cython mako setuptools wheel
  "$VENV/bin/pip" install -q pysph
fi
if [ ! -x "$LVENV/bin/python" ] || ! "$LVENV/bin/python" -c "import lammps" 2>/dev/null; then
  python3 -m venv "$LVENV"
  "$LVENV/bin/pip" install -q "lammps[mpi]==2025.7.22.4.0"
fi
PY="$VENV/bin/python"
LMP=$("$LVENV/bin/python" -c "import lammps, os; print(os.path.join(os.path.dirname(lammps.__file__), 'lmp'))")
SHIM="$WORK/libminimum_image_shim.so"
g++ -O2 -shared -fPIC benches/lammps/minimum_image_shim.cpp -o "$SHIM"
lammps() { LD_PRELOAD="$SHIM" LD_LIBRARY_PATH="$LVENV/lib" "$@"; }

SHIPPED=$("$PY" -c "import pysph, os; print(os.path.join(os.path.dirname(pysph.__file__), 'examples', 'solid_mech', 'taylor_bar.py'))")
# The example prints its EOS slope as S = 1800.0; the runs use 1.8, as the coldspray scene does
# (reference-data/materials/pysph_taylor_bar_steel.toml). The patched copy lives in $WORK only.
EXAMPLE="$WORK/taylor_bar_s1p8.py"
sed 's/^S = 1800.0$/S = 1.8/' "$SHIPPED" > "$EXAMPLE"
grep -q '^S = 1.8$' "$EXAMPLE" || { echo "the example no longer sets S = 1800.0: check the comparison" >&2; exit 1; }
cargo build --release -q
CS="$CARGO_TARGET_DIR/release/coldspray"

# PySPH compiles its equations on the first run (serial and OpenMP builds apart); a 1-step run of
# each builds that cache so that the timed runs measure the time stepping (plus start-up, which
# is included in every code's wall time).
"$PY" "$EXAMPLE" --tf 1e-9 -d "$WORK/warm" --disable-output >/dev/null 2>&1 || true
"$PY" "$EXAMPLE" --tf 1e-9 -d "$WORK/warm" --disable-output --openmp >/dev/null 2>&1 || true

# One timed run: its wall time (s) appended to $WORK/walls.tsv as "label round seconds"; its
# output kept in $WORK/<label>.log (the last round's).
: > "$WORK/walls.tsv"
timed() {
  local label=$1 round=$2; shift 2
  local t0 t1
  t0=$(date +%s.%N)
  "$@" > "$WORK/$label.log" 2>&1 || { echo "$label failed: see $WORK/$label.log" >&2; exit 1; }
  t1=$(date +%s.%N)
  printf '%s\t%s\t%s\n' "$label" "$round" "$(echo "$t1 - $t0" | bc)" >> "$WORK/walls.tsv"
  echo "round $round: $label $(tail -n1 "$WORK/walls.tsv" | cut -f3) s" >&2
}
for round in $(seq 1 "$ROUNDS"); do
  timed coldspray_1 "$round" "$CS" run studies/taylor-bar-pysph.toml --threads 1 --out "$WORK/cs1" --force --quiet
  timed lammps_h4_1 "$round" lammps "$LMP" -in benches/lammps/taylor_bar.lmp -var hfac 4.0 -log none
  timed lammps_h2_1 "$round" lammps "$LMP" -in benches/lammps/taylor_bar.lmp -var hfac 2.01 -log none
  timed coldspray_2 "$round" "$CS" run studies/taylor-bar-pysph.toml --threads 2 --out "$WORK/cs2" --force --quiet
  timed lammps_h4_2 "$round" lammps "$LVENV/bin/mpirun" -np 2 "$LMP" -in benches/lammps/taylor_bar.lmp -var hfac 4.0 -log none
  if [ "$round" -le "$PYSPH_ROUNDS" ]; then
    timed pysph_1 "$round" env OMP_NUM_THREADS=1 "$PY" "$EXAMPLE" -d "$WORK/serial" --pfreq 1000000
    timed pysph_2 "$round" env OMP_NUM_THREADS=2 "$PY" "$EXAMPLE" -d "$WORK/omp2" --openmp --pfreq 1000000
  fi
done

"$PY" benches/peers_compare.py "$WORK" "$OUT/peers_side_by_side.json"
