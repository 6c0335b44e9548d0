"""Where the aluminium's heat below the interface comes from, against resolution (session 27,
issue 13): `heat_sources.csv`.

Runs: as `interface_measures.py` (the calibrated study on steel without its cohesive zone, the
session-22 flags, to 60 ns, snapshots every 2 ns), made with code that writes each particle's
received heat to its snapshots (`viscous_heat_j_per_kg`, the artificial viscosity's,
and `plastic_heat_j_per_kg`, the Taylor-Quinney share of the plastic work):

    coldspray run STEEL.toml ... --out DIR/cC_V      (the command in interface_measures.py)
    python3 heat_sources.py DIR

For the intact aluminium at r = 3-12 um, in bands of distance from the nearest intact steel
particle (the bands of `interface_depth_profile.csv`), at t_contact + 20 ns: the mean temperature
rise T - T0 and the means of the two heats over c_p (in K, so that they can be set beside the
rise; conduction and the thermoelastic term make up the rest).

`heat_sources_layers.csv`: the gate-like reading of session 26 (the largest, over the aluminium at
the interface at t_contact + 20 ns, of each particle's history maximum since contact of a layer
mean over the aluminium within 1 or 2 um, `interface_measures.layer_mean`) for the temperature T,
for T less the viscous heat over c_p (the temperature without the artificial viscosity's share),
and for the plastic heat over c_p.
"""
import csv, os, sys
import numpy as np

from interface_measures import BANDS_M, D, contact_time, interface, layer_mean, snapshot

C_P = 898.0  # J/(kg K), al_pure (reference-data/materials/al_pure.toml)
T0 = 300.0  # K, the study's initial temperature


def bands(run, cells, after_s):
    dp = D / cells
    d = snapshot(run, int(round((contact_time(run, dp) + after_s) / 2e-9)))
    b, x = d["body_id"], d["position_m"]
    al, st = np.where((b == 0) & (d["failed"] == 0))[0], np.where((b == 1) & (d["failed"] == 0))[0]
    st = st[x[st, 1] > x[al, 1].min() - 3 * dp]
    al = al[(x[al, 1] < x[al, 1].min() + 6e-6) & (x[al, 0] > 3e-6) & (x[al, 0] < 12e-6)]
    dist = np.linalg.norm(x[al, None, :] - x[None, st, :], axis=2).min(1)
    out = []
    for lo, hi in BANDS_M:
        k = al[(dist >= lo) & (dist < hi)]
        out += [d["temperature_k"][k].mean() - T0, d["viscous_heat_j_per_kg"][k].mean() / C_P,
                d["plastic_heat_j_per_kg"][k].mean() / C_P]
    return out


FIELDS = ("temperature_k", "nonviscous_temperature_k", "plastic_heat_k")
LAYERS_M = (1e-6, 2e-6)


def with_derived(d):
    d["nonviscous_temperature_k"] = d["temperature_k"] - d["viscous_heat_j_per_kg"] / C_P
    d["plastic_heat_k"] = d["plastic_heat_j_per_kg"] / C_P
    return d


def layers(run, cells, after_s):
    dp = D / cells
    tc = contact_time(run, dp)
    k0, k1 = max(int(tc / 2e-9), 0), int(round((tc + after_s) / 2e-9))
    best = None
    for k in range(k0, k1 + 1):
        d = with_derived(snapshot(run, k))
        if best is None:
            best = np.zeros((len(FIELDS), len(LAYERS_M), len(d["failed"])))
        ia, _ = interface(d, dp)
        if len(ia):
            for a, field in enumerate(FIELDS):
                for b, radius in enumerate(LAYERS_M):
                    best[a, b, ia] = np.maximum(best[a, b, ia], layer_mean(d, ia, dp, radius, field))
    ia, _ = interface(d, dp)
    return [best[a, b, ia].max() for a in range(len(FIELDS)) for b in range(len(LAYERS_M))]


def main(root):
    runs = [(v, c, os.path.join(root, "c%d_%d" % (c, v))) for v in (455, 505, 630) for c in (28, 36, 44, 52, 60)]
    runs = [(v, c, run) for v, c, run in runs if os.path.exists(os.path.join(run, "summary.json"))]
    with open("heat_sources.csv", "w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        head = ["speed_m_per_s", "particles_per_diameter", "time_after_contact_s"]
        for lo, hi in BANDS_M:
            band = "%g_to_%g_um_below" % (lo * 1e6, hi * 1e6)
            head += ["al_temperature_rise_%s_k" % band, "al_viscous_heat_over_cp_%s_k" % band,
                     "al_plastic_heat_over_cp_%s_k" % band]
        out.writerow(head)
        for v, c, run in runs:
            out.writerow([v, c, "2e-08"] + ["%.0f" % x for x in bands(run, c, 20e-9)])
    with open("heat_sources_layers.csv", "w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(["speed_m_per_s", "particles_per_diameter", "time_after_contact_s"]
                     + ["al_max_layer_%gum_%s" % (r * 1e6, field) for field in FIELDS for r in LAYERS_M])
        for v, c, run in runs:
            out.writerow([v, c, "2e-08"] + ["%.1f" % x for x in layers(run, c, 20e-9)])


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
