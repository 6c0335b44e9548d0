#!/usr/bin/env bash
# Side by side with a peer: PySPH's 2D elastic–plastic Taylor bar (its example
# examples/solid_mech/taylor_bar.py, as shipped in the `pysph` package) against the same scene in
# coldspray (studies/taylor-bar-pysph.toml: same particles, kernel support 4 Δp, end time 25 µs,
# perfect plasticity Y = 600 MPa), serial and at 2 threads, measured in one run of this script on
# one machine. Prints particle-steps/s of each and the final bar length of each, and writes them
# to $OUT/pysph_side_by_side.json (default OUT=reports/bench).
#
# Not part of the test suite: it installs PySPH from the Python package registry into a virtual
# environment under ~/.cache/coldspray (no peer code is kept in this repository) and takes minutes.
#
#   bash benches/pysph_taylor_bar.sh
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-reports/bench}
VENV=${PYSPH_VENV:-$HOME/.cache/coldspray/pysph-venv}
WORK=${PYSPH_WORK:-$HOME/.cache/coldspray/pysph-work}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$HOME/.cache/coldspray/target}
mkdir -p "$OUT" "$WORK"

if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c "import pysph" 2>/dev/null; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q numpy cython mako setuptools wheel
  "$VENV/bin/pip" install -q pysph
fi
PY="$VENV/bin/python"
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
# is included in both codes' wall time).
"$PY" "$EXAMPLE" --tf 1e-9 -d "$WORK/warm" --disable-output >/dev/null 2>&1 || true
"$PY" "$EXAMPLE" --tf 1e-9 -d "$WORK/warm" --disable-output --openmp >/dev/null 2>&1 || true

time_run() { local t0 t1; t0=$(date +%s.%N); "$@" > "$WORK/last.log" 2>&1; t1=$(date +%s.%N); echo "$t1 - $t0" | bc; }

declare -A WALL
WALL[pysph_1]=$(OMP_NUM_THREADS=1 time_run "$PY" "$EXAMPLE" -d "$WORK/serial" --pfreq 1000000)
WALL[pysph_2]=$(OMP_NUM_THREADS=2 time_run "$PY" "$EXAMPLE" -d "$WORK/omp2" --openmp --pfreq 1000000)
WALL[coldspray_1]=$(time_run "$CS" run studies/taylor-bar-pysph.toml --threads 1 --out "$WORK/cs1" --force --quiet)
WALL[coldspray_2]=$(time_run "$CS" run studies/taylor-bar-pysph.toml --threads 2 --out "$WORK/cs2" --force --quiet)

"$PY" benches/pysph_compare.py "$WORK" "$OUT/pysph_side_by_side.json" \
  "${WALL[pysph_1]}" "${WALL[pysph_2]}" "${WALL[coldspray_1]}" "${WALL[coldspray_2]}"
