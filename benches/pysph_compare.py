"""Collect the side-by-side numbers of benches/pysph_taylor_bar.sh into one JSON file.

Arguments: WORK OUT_JSON WALL_PYSPH_1 WALL_PYSPH_2 WALL_COLDSPRAY_1 WALL_COLDSPRAY_2
(wall times in seconds, measured by the shell script around each run).
Final bar length: highest minus lowest particle of the bar plus one spacing (m), from the last
PySPH output and from coldspray's summary (particle height ratio times the bar width).
Throughput counts the bar's particles only in both codes (1407; the walls differ: PySPH one row
of 80 boundary particles, coldspray 3 rows of fixed particles). The two codes take different
steps to the same end time (PySPH: fixed 1 ns; coldspray: its CFL bound), so both the
particle-steps/s ratio and the time-to-solution ratio are given.
"""
import glob
import json
import os
import sys

from pysph.solver.utils import load

work, out = sys.argv[1], sys.argv[2]
walls = [float(w) for w in sys.argv[3:7]]
DX = 0.000384848
PYSPH_STEPS = round(2.5e-5 / 1e-9)


def pysph_final(folder):
    files = sorted(glob.glob(os.path.join(folder, "*.npz")) + glob.glob(os.path.join(folder, "*.hdf5")),
                   key=lambda f: int(f.rsplit("_", 1)[1].split(".")[0]))
    data = load(files[-1])
    bar = data["arrays"]["bar"]
    return len(bar.x), float(data["solver_data"]["t"]), float(bar.y.max() - bar.y.min() + DX)


def coldspray_final(folder):
    s = json.load(open(os.path.join(folder, "summary.json")))
    width = s["plan"]["bodies"][0]["spacing_m"] * 21
    return s["plan"]["bodies"][0]["particles"], s["steps"], s["end_time_s"], s["impact"]["height_ratio"] * width


rows = []
for threads, folder, wall in [(1, "serial", walls[0]), (2, "omp2", walls[1])]:
    n, t, length = pysph_final(os.path.join(work, folder))
    rows.append({"code": "pysph 1.0b2", "threads": threads, "bar_particles": n, "steps": PYSPH_STEPS,
                 "end_time_s": t, "wall_time_s": wall, "particle_steps_per_s": n * PYSPH_STEPS / wall,
                 "final_bar_length_m": length})
for threads, folder, wall in [(1, "cs1", walls[2]), (2, "cs2", walls[3])]:
    n, steps, t, length = coldspray_final(os.path.join(work, folder))
    rows.append({"code": "coldspray", "threads": threads, "bar_particles": n, "steps": steps,
                 "end_time_s": t, "wall_time_s": wall, "particle_steps_per_s": n * steps / wall,
                 "final_bar_length_m": length})
result = {
    "what": "PySPH 2D Taylor bar example (EOS slope corrected from 1800 to 1.8, see studies/taylor-bar-pysph.toml) "
            "against the same scene in coldspray; wall times include start-up",
    "initial_bar_length_m": 67 * DX,
    "rows": rows,
    "particle_steps_per_s_ratio_coldspray_over_pysph": {
        str(t): rows[2 + k]["particle_steps_per_s"] / rows[k]["particle_steps_per_s"] for k, t in enumerate([1, 2])
    },
    "time_to_solution_ratio_pysph_over_coldspray": {
        str(t): rows[k]["wall_time_s"] / rows[2 + k]["wall_time_s"] for k, t in enumerate([1, 2])
    },
    "final_length_difference_over_initial": (rows[2]["final_bar_length_m"] - rows[0]["final_bar_length_m"]) / (67 * DX),
}
json.dump(result, open(out, "w"), indent=2)
print(json.dumps(result, indent=2))
