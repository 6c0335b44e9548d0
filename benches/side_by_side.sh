#!/usr/bin/env bash
# Throughput of this checkout against a baseline commit, measured side by side in one run: both
# binaries built, then `coldspray bench` alternated ROUNDS times on each scene — the baseline,
# this checkout with the midpoint rule, the same with the pair loops' vector lanes compiled for
# baseline x86-64 only (COLDSPRAY_ISA=baseline: what the lanes' instruction set is worth), this
# checkout with the leapfrog — on THREADS threads at
# CELLS cells across, STEPS steps from 20 ns after contact; the best and median particle-steps/s
# of each, with ratios to the baseline (to this checkout's midpoint rule for a scene the
# baseline does not have). THREADS may be a list, e.g. THREADS=1,2: every bench then times each
# thread count in turn from the same start (`bench --threads 1,2`), and the table adds each run's
# speed-up over one thread (median of the rounds' own ratios), measured in the same run.
#
#   bash benches/side_by_side.sh [BASE_COMMIT] [ROUNDS]
#
# BASE_COMMIT defaults to 1d24da3 (main when the speed issue was filed). The baseline is built
# in a git worktree under $COLDSPRAY_BENCH_CACHE (default ~/.cache/coldspray/bench) and kept for
# later runs (a first build takes ~7 minutes on 2 cores). Writes reports/bench/side_by_side_t$THREADS.json
# and prints the table (side_by_side_t1_2.json for THREADS=1,2). Not part of the tests: performance is measured, never asserted.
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
# (may be empty: the default, AVX2 where the processor has it; see src/sph/lanes.rs); prints
# "threads particle-steps/s" for each thread count of THREADS.
bench() {
  local bin=$1 scene=$2 extra=$3 isa=${4:-} dir
  dir=$(mktemp -d)
  local sets=(--set "resolution.particles_per_diameter=$CELLS")
  [ -n "$extra" ] && sets+=(--set "$extra")
  COLDSPRAY_ISA=$isa RAYON_NUM_THREADS=${THREADS##*,} "$bin" bench "$ROOT/$scene" --data-dir "$ROOT/reference-data" "${sets[@]}" --steps "$STEPS" \
    --threads "$THREADS" --out "$dir" --force >/dev/null 2>&1
  python3 -c "import json,sys; [print(t['threads'], t['particle_steps_per_s']) for t in json.load(open(sys.argv[1]))['bench']['timings']]" "$dir/bench.json"
  rm -rf "$dir"
}

RESULTS=$(mktemp)
for round in $(seq 1 "$ROUNDS"); do
  for scene in "${SCENES[@]}"; do
    label=$(basename "$scene" .toml)
    echo "round $round: $label" >&2
    if git -C "$ROOT" cat-file -e "$BASE:$scene" 2>/dev/null; then
      bench "$OLD" "$scene" "" | sed "s/^/$label baseline $round /" >>"$RESULTS"
    fi
    bench "$NEW" "$scene" "" | sed "s/^/$label midpoint $round /" >>"$RESULTS"
    bench "$NEW" "$scene" "" baseline | sed "s/^/$label midpoint-scalar-lanes $round /" >>"$RESULTS"
    bench "$NEW" "$scene" 'time.integrator="leapfrog"' | sed "s/^/$label leapfrog $round /" >>"$RESULTS"
  done
done

python3 - "$RESULTS" "$OUT/side_by_side_t${THREADS//,/_}.json" "$BASE" "$(git -C "$ROOT" rev-parse --short HEAD)" "$THREADS" "$CELLS" "$STEPS" <<'EOF'
import json, statistics, sys
rows, out, base, head, threads, cells, steps = sys.argv[1:8]
counts = [int(t) for t in threads.split(",")]
data = {}  # scene -> run -> threads -> round -> particle-steps/s
for line in open(rows):
    label, which, rnd, t, value = line.split()
    data.setdefault(label, {}).setdefault(which, {}).setdefault(int(t), {})[int(rnd)] = float(value)
table = []
scaling = len(counts) > 1
print(f"| scene | run | threads | particle-steps/s ({cells} cells) | median ratio | best ratio | against |"
      + (" speed-up over 1 thread (median, rounds) |" if scaling else ""))
print("|---|---|---|---|---|---|---|" + ("---|" if scaling else ""))
for label, d in data.items():
    ref = "baseline" if "baseline" in d else "midpoint"
    for which, by_t in d.items():
        for t, by_round in by_t.items():
            values = [by_round[r] for r in sorted(by_round)]
            refs = list(d[ref][t].values())
            med = statistics.median(values) / statistics.median(refs)
            best = max(values) / max(refs)
            name = f"baseline {base}" if which == "baseline" else f"{head} {which}"
            row = {"scene": label, "run": which, "threads": t, "particle_steps_per_s": values,
                   "median_ratio": med, "best_ratio": best, "against": ref}
            cell = ""
            if scaling and t != counts[0]:
                ups = [by_round[r] / by_t[counts[0]][r] for r in sorted(by_round)]
                row["speed_up_over_first"] = ups
                cell = f" {statistics.median(ups):.2f} ({' / '.join(f'{u:.2f}' for u in ups)}) |"
            elif scaling:
                cell = " |"
            table.append(row)
            print(f"| {label} | {name} | {t} | {' / '.join(f'{x:.3e}' for x in values)} | {med:.2f} | {best:.2f} | {ref} |" + cell)
json.dump({"baseline_commit": base, "commit": head, "threads": counts if scaling else counts[0],
           "cells_across": int(cells), "steps": int(steps), "rows": table}, open(out, "w"), indent=1)
EOF
