"""Collect the EXPLORATORY temperature-gate sweeps of session 25 into `temperature_gate.csv`.

Each sweep is `coldspray sweep` of studies/al-steel-window-balsara-rz-calibrated.toml with its
`[contact.cohesive_zone.activation]` section replaced by

    measure = "temperature"
    threshold = T0      # K
    ramp = DT           # K
    pair = "larger"     # the hotter side of each bond: the aluminium's

and, for the layer rows, `average_radius_m = 2e-6` (no `pressure_floor_pa`: the floor belongs
to the impulse measures), σ0 = 1e8 Pa and δc = 1 µm
unchanged, the session-22 flags (`--data-dir reference-data --set axis_images=signed --set
axis_guard=ring --set spall_model=fail_averaged --set materials.al_pure.spall_strength_pa=1.2e9`),
`--set contact.cohesive_zone.thermal_softening=false` where the table says so, and
`--set resolution.particles_per_diameter=C` for C other than 36, written to DIR/TAG:

    python3 temperature_gate.py DIR

TAG, threshold, ramp, layer radius, resolution and softening as listed in SWEEPS below (several
folders of one setting are sweeps over different speeds).
"""
import csv, os, sys

SWEEPS = [  # (folder, threshold K, ramp K, layer radius m or "" for the point value, particles per diameter, thermal_softening)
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
]


def main(root):
    with open("temperature_gate.csv", "w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(["activation_threshold_k", "activation_ramp_k", "average_radius_m", "thermal_softening", "particles_per_diameter",
                      "speed_m_per_s", "outcome", "adhesion_energy_j", "rebound_energy_j", "bonded_fraction",
                      "bonded_length_m", "restitution", "decided_after_contact_s"])
        seen = set()
        for tag, threshold, ramp, radius, cells, soft in SWEEPS:
            path = os.path.join(root, tag, "sweep.csv")
            if not os.path.exists(path):
                continue
            for x in csv.DictReader(open(path)):
                key = (threshold, radius, soft, cells, float(x["speed_m_per_s"]))
                if key in seen:  # a rerun (the bit-identity check of session 25): keep the first
                    continue
                seen.add(key)
                out.writerow([threshold, ramp, radius, soft, cells, "%g" % float(x["speed_m_per_s"]), x["outcome"],
                              "%.3e" % float(x["adhesion_energy_j_per_m"]), "%.3e" % float(x["rebound_energy_j_per_m"]),
                              "%.3f" % float(x["bonded_fraction"]), "%.3e" % float(x["bonded_length_m"]),
                              "%.4f" % float(x["restitution"]), "%.3e" % float(x["decided_after_contact_s"])])


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
