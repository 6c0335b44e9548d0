"""Where the 1 um layer gate's bonds lie over time (session 26, issue 13; EXPLORATORY):
`layer_gate_bonds.csv`, from two `coldspray run`s of studies/al-steel-window-temperature-layer-rz.toml
to 125 ns, snapshots every 5 ns (session 26 ran them from the sweeps' copy of the calibrated study
with the flags of `temperature_gate.py`: the same plan but for its name):

    coldspray run studies/al-steel-window-temperature-layer-rz.toml --set particle.velocity_m_per_s=V
      --set resolution.particles_per_diameter=C --set time.end_time_s=125e-9
      --set output.snapshot_interval_s=5e-9 --threads 1 --out DIR/cC_V

at C = 60, V = 505 (judged: rebounded, every bond broken) and C = 52, V = 508.75 (deposited).

    python3 layer_gate_bonds.py DIR

For each snapshot (its time from snapshots.pvd): the aluminium particles with a bond strength above zero, their count, the
smallest and largest ring radius among them, the largest bond strength, and the mean axial
velocity of the intact aluminium (positive away from the substrate).
"""
import csv, os, re, sys

import numpy as np

from rim_uplift import read_vtu

RUNS = (("c60_505", 60, 505.0), ("c52_508.75", 52, 508.75))


def main(root):
    with open("layer_gate_bonds.csv", "w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(["particles_per_diameter", "speed_m_per_s", "time_s", "bonded_al_particles",
                      "bonded_min_radius_m", "bonded_max_radius_m", "max_bond_strength", "al_mean_axial_velocity_m_per_s"])
        for tag, cells, speed in RUNS:
            pvd = open(os.path.join(root, tag, "snapshots.pvd")).read()
            for t, name in re.findall(r'timestep="([^"]+)" part="0" file="([^"]+)"', pvd):
                d = read_vtu(os.path.join(root, tag, name))
                al = (d["body_id"] == 0) & (d["failed"] == 0)
                bonded = al & (d["bond_strength"] > 0)
                r = d["position_m"][bonded, 0]
                out.writerow([cells, "%g" % speed, "%.3e" % float(t), int(bonded.sum()),
                              "%.2e" % r.min() if len(r) else "", "%.2e" % r.max() if len(r) else "",
                              "%.3f" % d["bond_strength"][bonded].max() if len(r) else "0",
                              "%.2f" % d["velocity_m_per_s"][al, 1].mean()])


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
