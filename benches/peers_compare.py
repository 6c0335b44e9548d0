"""Collect the side-by-side numbers of benches/peers_taylor_bar.sh into one JSON file and print
the table.

Arguments: WORK OUT_JSON. WORK holds walls.tsv (label, round, wall seconds, measured by the shell
script around each run, start-up included), each label's last log, PySPH's output folders and
coldspray's run folders.
Final bar length: highest minus lowest particle of the bar plus one spacing (m): from the last
PySPH output, from LAMMPS' FINAL line (the same formula in its input) and from coldspray's summary
(particle height ratio times the bar width). Throughput counts the bar's 1 407 particles in
every code (the walls differ: PySPH one row of 80 boundary particles, coldspray 3 rows of fixed
particles, LAMMPS a harmonic wall with no particles). The codes take different steps to the same
end time (PySPH: fixed 1 ns; coldspray: its CFL bound; LAMMPS: fix smd/adjust_dt), so both
particle-steps/s and the wall time to 25 µs are given.
"""
import csv
import glob
import json
import os
import re
import statistics
import sys

from pysph.solver.utils import load

work, out = sys.argv[1], sys.argv[2]
DX = 0.000384848
INITIAL = 67 * DX
PYSPH_STEPS = round(2.5e-5 / 1e-9)

walls = {}
for label, _round, seconds in csv.reader(open(os.path.join(work, "walls.tsv")), delimiter="\t"):
    walls.setdefault(label, []).append(float(seconds))


def pysph_final(folder):
    files = sorted(glob.glob(os.path.join(folder, "*.npz")) + glob.glob(os.path.join(folder, "*.hdf5")),
                   key=lambda f: int(f.rsplit("_", 1)[1].split(".")[0]))
    data = load(files[-1])
    bar = data["arrays"]["bar"]
    return len(bar.x), PYSPH_STEPS, float(data["solver_data"]["t"]), float(bar.y.max() - bar.y.min() + DX)


def lammps_final(label):
    text = open(os.path.join(work, label + ".log")).read()
    m = re.search(r"FINAL steps (\d+) time_s (\S+) bar_particles (\d+) final_bar_length_m (\S+)", text)
    if m is None:
        sys.exit(f"no FINAL line in {label}.log")
    return int(m.group(3)), int(m.group(1)), float(m.group(2)), float(m.group(4))


def coldspray_final(folder):
    s = json.load(open(os.path.join(work, folder, "summary.json")))
    width = s["plan"]["bodies"][0]["spacing_m"] * 21
    return s["plan"]["bodies"][0]["particles"], s["steps"], s["end_time_s"], s["impact"]["height_ratio"] * width


CODES = [
    ("coldspray_1", "coldspray", "updated-Lagrangian SPH, corrected gradients, midpoint rule", 1, 4.0,
     lambda: coldspray_final("cs1")),
    ("coldspray_2", "coldspray", "updated-Lagrangian SPH, corrected gradients, midpoint rule", 2, 4.0,
     lambda: coldspray_final("cs2")),
    ("lammps_h4_1", "LAMMPS-SMD 2025.7.22 (PyPI wheel)", "total-Lagrangian SPH (smd/tlsph), hourglass control", 1, 4.0,
     lambda: lammps_final("lammps_h4_1")),
    ("lammps_h4_2", "LAMMPS-SMD 2025.7.22 (PyPI wheel), 2 MPI ranks",
     "total-Lagrangian SPH (smd/tlsph), hourglass control", 2, 4.0, lambda: lammps_final("lammps_h4_2")),
    ("lammps_h2_1", "LAMMPS-SMD 2025.7.22 (PyPI wheel)", "total-Lagrangian SPH (smd/tlsph), hourglass control", 1, 2.01,
     lambda: lammps_final("lammps_h2_1")),
    ("pysph_1", "PySPH 1.0b2", "updated-Lagrangian SPH (Gray et al. 2001), Wendland quintic", 1, 4.0,
     lambda: pysph_final(os.path.join(work, "serial"))),
    ("pysph_2", "PySPH 1.0b2, OpenMP", "updated-Lagrangian SPH (Gray et al. 2001), Wendland quintic", 2, 4.0,
     lambda: pysph_final(os.path.join(work, "omp2"))),
]

rows = []
for label, code, scheme, threads, support, final in CODES:
    if label not in walls:
        continue
    n, steps, t, length = final()
    best, median = min(walls[label]), statistics.median(walls[label])
    rows.append({"label": label, "code": code, "scheme": scheme, "threads": threads,
                 "kernel_support_over_spacing": support, "bar_particles": n, "steps": steps, "end_time_s": t,
                 "rounds": len(walls[label]), "wall_time_best_s": best, "wall_time_median_s": median,
                 "particle_steps_per_s_best": n * steps / best, "particle_steps_per_s_median": n * steps / median,
                 "final_bar_length_m": length, "final_length_change_over_initial": (length - INITIAL) / INITIAL})

ref = {r["threads"]: r for r in rows if r["code"] == "coldspray"}
for r in rows:
    base = ref.get(r["threads"])
    if base is not None:
        r["wall_time_over_coldspray"] = r["wall_time_best_s"] / base["wall_time_best_s"]
        r["final_length_minus_coldspray_over_initial"] = (r["final_bar_length_m"] - base["final_bar_length_m"]) / INITIAL

result = {
    "what": "PySPH's 2D Taylor bar (EOS slope corrected from 1800 to 1.8, see studies/taylor-bar-pysph.toml), the same "
            "bar in LAMMPS-SMD TLSPH (benches/lammps/taylor_bar.lmp) and in coldspray, measured in one run of "
            "benches/peers_taylor_bar.sh; wall times include start-up; best and median over the rounds",
    "initial_bar_length_m": INITIAL,
    "rows": rows,
}
json.dump(result, open(out, "w"), indent=2)
print("| code | scheme | threads | support/Δp | steps | wall to 25 µs best / median (s) | particle-steps/s (best) | "
      "wall / coldspray | final length (mm) |")
print("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r['code']} | {r['scheme']} | {r['threads']} | {r['kernel_support_over_spacing']} | {r['steps']} | "
          f"{r['wall_time_best_s']:.2f} / {r['wall_time_median_s']:.2f} | {r['particle_steps_per_s_best']:.3g} | "
          f"{r.get('wall_time_over_coldspray', float('nan')):.2f} | {1e3 * r['final_bar_length_m']:.2f} |")
