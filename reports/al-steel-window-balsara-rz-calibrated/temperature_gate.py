"""Collect the EXPLORATORY temperature-gate sweeps of sessions 25-26 into `temperature_gate.csv`.

Each sweep is `coldspray sweep` of studies/al-steel-window-balsara-rz-calibrated.toml with its
`[contact.cohesive_zone.activation]` section replaced by

    measure = "temperature"
    threshold = T0      # K
    ramp = DT           # K
    pair = "larger"     # the hotter side of each bond: the aluminium's

and, for the layer rows, `average_radius_m = L` (2e-6 or 1e-6; no `pressure_floor_pa`: the floor belongs
to the impulse measures), σ0 = 1e8 Pa and δc = 1 µm
unchanged, the session-22 flags (`--data-dir reference-data --set axis_images=signed --set
axis_guard=ring --set spall_model=fail_averaged --set materials.al_pure.spall_strength_pa=1.2e9`),
`--set contact.cohesive_zone.thermal_softening=false` where the table says so, and
`--set resolution.particles_per_diameter=C` for C other than 36, written to DIR/TAG:

    python3 temperature_gate.py DIR

Rows already in the CSV whose folder is not in DIR are kept (sessions 25 and 26 ran on different
machines), so the table only grows; a folder that is present replaces its rows.

TAG, threshold, ramp, layer radius, resolution and softening as listed in SWEEPS below (several
folders of one setting are sweeps over different speeds).
"""
import csv, os, sys

SWEEPS = [  # (folder, threshold K, ramp K, layer radius m or "" for the point value, particles per diameter, thermal_softening[, changed, value])
    ("T575_nosoft_36", 575.0, 50.0, "", 36, "false"),
    ("T650_nosoft_36", 650.0, 40.0, "", 36, "false"),
    ("T650_nosoft_44", 650.0, 40.0, "", 44, "false"),
    ("T650_nosoft_44b", 650.0, 40.0, "", 44, "false"),
    ("T650_soft_36", 650.0, 40.0, "", 36, "true"),
    ("L2_T540_nosoft_36", 540.0, 20.0, 2e-6, 36, "false"),
    ("L2_T540_nosoft_36b", 540.0, 20.0, 2e-6, 36, "false"),
    ("L2_T540_nosoft_36c", 540.0, 20.0, 2e-6, 36, "false"),
    ("L2_T540_nosoft_44", 540.0, 20.0, 2e-6, 44, "false"),
    ("L2_T540_nosoft_44b", 540.0, 20.0, 2e-6, 44, "false"),
    ("L2_T540_nosoft_52", 540.0, 20.0, 2e-6, 52, "false"),
    ("L2_T540_nosoft_52b", 540.0, 20.0, 2e-6, 52, "false"),  # with the deviation-form sum
    # session 26: a 1 um layer, threshold 600 K, at 28-60 cells (all with the deviation-form sum)
    ("L1_T600_28", 600.0, 20.0, 1e-6, 28, "false"),
    ("L1_T600_36", 600.0, 20.0, 1e-6, 36, "false"),
    ("L1_T600_36b", 600.0, 20.0, 1e-6, 36, "false"),
    ("L1_T600_44", 600.0, 20.0, 1e-6, 44, "false"),
    ("L1_T600_52", 600.0, 20.0, 1e-6, 52, "false"),
    ("L1_T600_60", 600.0, 20.0, 1e-6, 60, "false"),
    ("L1_T600_60b", 600.0, 20.0, 1e-6, 60, "false"),
    ("L1_T600_60c", 600.0, 20.0, 1e-6, 60, "false"),
    ("L1_T600_60d", 600.0, 20.0, 1e-6, 60, "false"),
    ("L1_T600_60e", 600.0, 20.0, 1e-6, 60, "false"),
    ("L1_T600_52b", 600.0, 20.0, 1e-6, 52, "false"),
    ("L1_T600_44_band1", 600.0, 20.0, 1e-6, 44, "false"),
    ("L1_T600_44_band2", 600.0, 20.0, 1e-6, 44, "false"),
    ("L1_T600_52_band1", 600.0, 20.0, 1e-6, 52, "false"),
    ("L1_T600_52_band2", 600.0, 20.0, 1e-6, 52, "false"),
    ("L1_T600_44b", 600.0, 20.0, 1e-6, 44, "false"),
    ("L1_T600_36c", 600.0, 20.0, 1e-6, 36, "false"),
    ("L1_T600_36_high", 600.0, 20.0, 1e-6, 36, "false"),
    ("L1_T600_36_band1", 600.0, 20.0, 1e-6, 36, "false"),
    ("L1_T600_36_band2", 600.0, 20.0, 1e-6, 36, "false"),
    ("L1_T600_36_band3", 600.0, 20.0, 1e-6, 36, "false"),
    # the 36-cell bracket with one value changed (`--set PATH=VALUE`): the `changed` and `value` columns
    ("L1_T600_36_h12", 600.0, 20.0, 1e-6, 36, "false", "resolution.smoothing_length_over_spacing", "1.2"),
    ("L1_T600_36_h15", 600.0, 20.0, 1e-6, 36, "false", "resolution.smoothing_length_over_spacing", "1.5"),
    ("L1_T600_36_c015", 600.0, 20.0, 1e-6, 36, "false", "time.courant", "0.15"),
    ("L1_T600_36_c010", 600.0, 20.0, 1e-6, 36, "false", "time.courant", "0.1"),
]


HEADER = ["activation_threshold_k", "activation_ramp_k", "average_radius_m", "thermal_softening", "particles_per_diameter",
          "speed_m_per_s", "outcome", "adhesion_energy_j", "rebound_energy_j", "bonded_fraction",
          "bonded_length_m", "restitution", "decided_after_contact_s", "changed", "value"]


def key(row):
    """A row's setting and speed: (threshold, radius, softening, cells, speed, changed, value)."""
    return (float(row[0]), row[2], row[3], int(row[4]), float(row[5]), row[13], row[14])


def main(root):
    # Rows already in the CSV whose sweep folder is not under ROOT are kept: the runs of an earlier
    # session need not be on this machine for the table to grow.
    kept = {}
    if os.path.exists("temperature_gate.csv"):
        for row in list(csv.reader(open("temperature_gate.csv")))[1:]:
            row += [""] * (len(HEADER) - len(row))  # rows written before the changed/value columns
            kept[key(row)] = row
    seen = set()
    for tag, threshold, ramp, radius, cells, soft, *change in SWEEPS:
        path = os.path.join(root, tag, "sweep.csv")
        if not os.path.exists(path):
            continue
        for x in csv.DictReader(open(path)):
            row = [str(threshold), str(ramp), "%g" % radius if radius != "" else "", soft, str(cells),
                   "%g" % float(x["speed_m_per_s"]), x["outcome"],
                   "%.3e" % float(x["adhesion_energy_j_per_m"]), "%.3e" % float(x["rebound_energy_j_per_m"]),
                   "%.3f" % float(x["bonded_fraction"]), "%.3e" % float(x["bonded_length_m"]),
                   "%.4f" % float(x["restitution"]), "%.3e" % float(x["decided_after_contact_s"])] + (change or ["", ""])
            if key(row) in seen:  # a rerun (the bit-identity check of session 25): keep the first
                continue
            seen.add(key(row))
            kept[key(row)] = row
    with open("temperature_gate.csv", "w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(HEADER)
        for row in sorted(kept.values(), key=lambda r: (r[2] != "", r[2], r[3], float(r[0]), r[13], r[14], int(r[4]), float(r[5]))):
            out.writerow(row)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
