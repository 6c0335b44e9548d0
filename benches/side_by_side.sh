#!/usr/bin/env bash
# Throughput of this checkout against a baseline commit, measured side by side in one run: both
# binaries built, then `coldspray bench` alternated ROUNDS times on each scene — the baseline,
# this checkout with the midpoint rule, the same with the pair loops' vector lanes compiled for
# baseline x86-64 only (COLDSPRAY_ISA=baseline: what the lanes' instruction set is worth), this
# checkout with the leapfrog — on THREADS threads at
# CELLS cells across, STEPS steps from 20 ns after contact; the best and median particle-steps/s
# of each, with ratios to the baseline (to this checkout's midpoint rule for a scene the
# baseline does not have).
#
#   bash benches/side_by_side.sh [BASE_COMMIT] [ROUNDS]
#
# BASE_COMMIT defaults to 1d24da3 (main when the speed issue was filed). The baseline is built
# in a git worktree under $COLDSPRAY_BENCH_CACHE (default ~/.cache/coldspray/bench) and kept for
# later runs (a first build takes ~7 minutes on 2 cores). Writes reports/bench/side_by_side_t$THREADS.json
# and prints the table. Not part of the tests: performance is measured, never asserted.
set -euo pipefail
BASE=${1:-1d24da3}
ROUNDS=${2:-3}
THREADS=${THREADS:-1}
CELLS=${CELLS:-20}
STEPS=${STEPS:-40}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
CACHE=${COLDSPRAY_BENCH_CACHE:-$HOME/.cache/coldspray/bench}
OUT=${OUT:-$ROOT/reports/bench}
mkdir -p "$CACHE" "$OUT"

SCENES=(studies/cu-steel-700.toml studies/cu-steel-700-rz.toml)

echo "building this checkout" >&2
(cd "$ROOT" && cargo build --release --quiet)
NEW=${CARGO_TARGET_DIR:-$ROOT/target}/release/coldspray
BASE_DIR=$CACHE/base-$BASE
if [ ! -x "$BASE_DIR/target/release/coldspray" ]; then
  echo "building the baseline $BASE in $BASE_DIR (minutes)" >&2
  rm -rf "$BASE_DIR"
  git -C "$ROOT" worktree prune
  git -C "$ROOT" worktree add --detach "$BASE_DIR" "$BASE" >&2
  (cd "$BASE_DIR" && CARGO_TARGET_DIR="$BASE_DIR/target" cargo build --release --quiet)
fi
OLD=$BASE_DIR/target/release/coldspray

# One bench run: binary, scene, extra --set (may be empty), instruction set of the vector lanes
# (may be empty: the default, AVX2 where the processor has it; see src/sph/lanes.rs); prints particle-steps/s.
bench() {
  local bin=$1 scene=$2 extra=$3 isa=${4:-} dir
  dir=$(mktemp -d)
  local sets=(--set "resolution.particles_per_diameter=$CELLS")
  [ -n "$extra" ] && sets+=(--set "$extra")
  COLDSPRAY_ISA=$isa RAYON_NUM_THREADS=$THREADS "$bin" bench "$ROOT/$scene" --data-dir "$ROOT/reference-data" "${sets[@]}" --steps "$STEPS" \
    --threads "$THREADS" --out "$dir" --force >/dev/null 2>&1
  python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['bench']['timings'][0]['particle_steps_per_s'])" "$dir/bench.json"
  rm -rf "$dir"
}

RESULTS=$(mktemp)
for round in $(seq 1 "$ROUNDS"); do
  for scene in "${SCENES[@]}"; do
    label=$(basename "$scene" .toml)
    echo "round $round: $label" >&2
    if git -C "$ROOT" cat-file -e "$BASE:$scene" 2>/dev/null; then
      echo "$label baseline $(bench "$OLD" "$scene" "")" >>"$RESULTS"
    fi
    echo "$label midpoint $(bench "$NEW" "$scene" "")" >>"$RESULTS"
    echo "$label midpoint-scalar-lanes $(bench "$NEW" "$scene" "" baseline)" >>"$RESULTS"
    echo "$label leapfrog $(bench "$NEW" "$scene" 'time.integrator="leapfrog"')" >>"$RESULTS"
  done
done

python3 - "$RESULTS" "$OUT/side_by_side_t$THREADS.json" "$BASE" "$(git -C "$ROOT" rev-parse --short HEAD)" "$THREADS" "$CELLS" "$STEPS" <<'EOF'
import json, statistics, sys
rows, out, base, head, threads, cells, steps = sys.argv[1:8]
data = {}
for line in open(rows):
    label, which, value = line.split()
    data.setdefault(label, {}).setdefault(which, []).append(float(value))
table = []
print(f"| scene | run | particle-steps/s ({threads} thread(s), {cells} cells) | median ratio | best ratio | against |")
print("|---|---|---|---|---|---|")
for label, d in data.items():
    ref = "baseline" if "baseline" in d else "midpoint"
    for which, values in d.items():
        med = statistics.median(values) / statistics.median(d[ref])
        best = max(values) / max(d[ref])
        name = f"baseline {base}" if which == "baseline" else f"{head} {which}"
        table.append({"scene": label, "run": which, "particle_steps_per_s": values,
                      "median_ratio": med, "best_ratio": best, "against": ref})
        print(f"| {label} | {name} | {' / '.join(f'{x:.3e}' for x in values)} | {med:.2f} | {best:.2f} | {ref} |")
json.dump({"baseline_commit": base, "commit": head, "threads": int(threads), "cells_across": int(cells),
           "steps": int(steps), "rows": table}, open(out, "w"), indent=1)
EOF
