"""How the candidate bond-activation measures of the aluminium side converge with resolution
(sessions 25-26, issue 13): `interface_measures.csv` and `interface_depth_profile.csv`.

Runs: the calibrated study on steel with its `[contact.cohesive_zone]` (and activation) sections
removed, so nothing bonds and every resolution sees the same mechanics, with the session-22
flags, to 60 ns, snapshots every 2 ns, at 455, 505 and 630 m/s and 28/36/44/52 cells (455 m/s,
60 cells at 455 and 505 m/s and the 1 and 3 um layers: session 26):

    coldspray run STEEL.toml --data-dir reference-data --set particle.velocity_m_per_s=V
      --set resolution.particles_per_diameter=C --set time.end_time_s=60e-9
      --set output.snapshot_interval_s=2e-9 --set axis_images=signed --set axis_guard=ring
      --set spall_model=fail_averaged --set materials.al_pure.spall_strength_pa=1.2e9
      --threads 1 --out DIR/cC_V

    python3 interface_measures.py DIR

An aluminium particle is at the interface when an intact steel particle lies within 1.5 of its
lattice spacings dp = D / C. For each aluminium particle the script keeps the largest plastic
strain and temperature it has had at the interface over the snapshots since contact (a bond's
strength never decreases, so the gate reads a history), and reports, for the particles at the
interface at t_contact + 20 ns and + 40 ns, the ring area 2 pi r dp (over pi R0^2, R0 = 12.5 um)
of those whose history passed each level. t_contact: the first snapshot's gap less one spacing,
over the speed. The steel side's largest plastic strain and temperature at the interface are given
too: the pair mean halves the aluminium's strain (steel <= 0.6). Last columns: the largest
point temperature, the largest mean temperatures and the largest mean plastic strains over the
aluminium within LAYERS_M = 1, 2, 3 um
(weight (1 - d^2/L^2)^2 times the ring radius, as a ring's mass; the solver's
`average_radius_m` weighs by areal mass, so this is its post-processed twin, not the same
number), each the history maximum of the particles at the interface at the read time.
"""
import csv, os, sys
import numpy as np

from rim_uplift import read_vtu  # the VTU reader of this page's scripts

D, A0 = 25e-6, np.pi * 12.5e-6 ** 2
STRAINS, TEMPERATURES = (2.0, 3.0, 4.0), (550.0, 600.0, 650.0)
LAYERS_M = (1e-6, 2e-6, 3e-6)  # radii of the layer means of the temperature (as `average_radius_m`)


def snapshot(run, k):
    return read_vtu(os.path.join(run, "snapshots", "snapshot_%04d.vtu" % k))


def contact_time(run, dp):
    d = snapshot(run, 0)
    b, z = d["body_id"], d["position_m"][:, 1]
    return (z[b == 0].min() - z[b == 1].max() - dp) / abs(d["velocity_m_per_s"][b == 0, 1].mean())


def interface(d, dp):
    """Indices of the intact aluminium particles with an intact steel particle within 1.5 dp, and
    the index of that nearest steel particle."""
    b, x, ok = d["body_id"], d["position_m"], d["failed"] == 0
    al, st = np.where((b == 0) & ok)[0], np.where((b == 1) & ok)[0]
    st = st[x[st, 1] > x[al, 1].min() - 3 * dp]
    if len(st) == 0:  # before contact
        return al[:0], al[:0]
    dist, near = np.empty(len(al)), np.empty(len(al), dtype=int)
    for a in range(0, len(al), 256):
        dd = np.linalg.norm(x[al[a : a + 256], None, :] - x[None, st, :], axis=2)
        dist[a : a + 256], near[a : a + 256] = dd.min(1), st[dd.argmin(1)]
    keep = dist < 1.5 * dp
    return al[keep], near[keep]


def layer_mean(d, ia, dp, radius, field="temperature_k"):
    """Mean of `field` over the intact aluminium within `radius` (m) of each particle of `ia`."""
    x, b, t = d["position_m"], d["body_id"], d[field]
    al = np.where((b == 0) & (d["failed"] == 0))[0]
    al = al[x[al, 1] < x[ia, 1].max() + radius + dp]
    dd = np.linalg.norm(x[ia, None, :] - x[None, al, :], axis=2)
    w = np.where(dd < radius, (1 - (dd / radius) ** 2) ** 2, 0.0) * x[None, al, 0]
    return (w * t[None, al]).sum(1) / w.sum(1)


def measure(run, cells, after_s):
    dp = D / cells
    tc = contact_time(run, dp)
    k0, k1 = max(int(tc / 2e-9), 0), int(round((tc + after_s) / 2e-9))
    eps = temp = None
    steel_eps = steel_t = 0.0
    for k in range(k0, k1 + 1):
        d = snapshot(run, k)
        if eps is None:
            eps, temp = np.zeros(len(d["failed"])), np.zeros(len(d["failed"]))
            layer = np.zeros((len(LAYERS_M), len(d["failed"])))
            layer_eps = np.zeros((len(LAYERS_M), len(d["failed"])))
        ia, js = interface(d, dp)
        eps[ia] = np.maximum(eps[ia], d["plastic_strain"][ia])
        temp[ia] = np.maximum(temp[ia], d["temperature_k"][ia])
        if len(ia):
            for n, radius in enumerate(LAYERS_M):
                layer[n, ia] = np.maximum(layer[n, ia], layer_mean(d, ia, dp, radius))
                layer_eps[n, ia] = np.maximum(layer_eps[n, ia], layer_mean(d, ia, dp, radius, "plastic_strain"))
        if len(js):
            steel_eps = max(steel_eps, d["plastic_strain"][js].max())
            steel_t = max(steel_t, d["temperature_k"][js].max())
    ia, _ = interface(d, dp)
    w = 2 * np.pi * d["position_m"][ia, 0] * dp
    return ([w.sum() / A0] + [w[eps[ia] > g].sum() / A0 for g in STRAINS] + [w[temp[ia] > g].sum() / A0 for g in TEMPERATURES]
            + [steel_eps, steel_t, temp[ia].max()] + [layer[n, ia].max() for n in range(len(LAYERS_M))]
            + [layer_eps[n, ia].max() for n in range(len(LAYERS_M))])


BANDS_M = ((0, 1e-6), (1e-6, 2e-6), (2e-6, 3e-6), (3e-6, 4e-6), (4e-6, 5e-6))


def depth_profile(run, cells, after_s):
    """Mean temperature of the intact aluminium at r = 3-12 um in bands of distance from the
    nearest intact steel particle (BANDS_M), at t_contact + after_s: how the heat below the
    interface depends on the resolution."""
    dp = D / cells
    d = snapshot(run, int(round((contact_time(run, dp) + after_s) / 2e-9)))
    b, x, t = d["body_id"], d["position_m"], d["temperature_k"]
    al, st = np.where((b == 0) & (d["failed"] == 0))[0], np.where((b == 1) & (d["failed"] == 0))[0]
    st = st[x[st, 1] > x[al, 1].min() - 3 * dp]
    al = al[(x[al, 1] < x[al, 1].min() + 6e-6) & (x[al, 0] > 3e-6) & (x[al, 0] < 12e-6)]
    dist = np.linalg.norm(x[al, None, :] - x[None, st, :], axis=2).min(1)
    return [t[al[(dist >= lo) & (dist < hi)]].mean() for lo, hi in BANDS_M]


def ledger(run, at_s):
    """Plastic work and artificial-viscous dissipation over the initial kinetic energy at `at_s`
    (the history row nearest to it)."""
    rows = list(csv.DictReader(open(os.path.join(run, "history.csv"))))
    ke0 = float(rows[0]["kinetic_energy_j"])
    r = min(rows, key=lambda r: abs(float(r["time_s"]) - at_s))
    return [float(r["plastic_work_j"]) / ke0, float(r["viscous_dissipation_j"]) / ke0, float(r["kinetic_energy_j"]) / ke0]


def main(root):
    runs = [(v, c, os.path.join(root, "c%d_%d" % (c, v))) for v in (455, 505, 630) for c in (28, 36, 44, 52, 60)]
    runs = [(v, c, run) for v, c, run in runs if os.path.exists(os.path.join(run, "summary.json"))]
    with open("interface_depth_profile.csv", "w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(["speed_m_per_s", "particles_per_diameter", "time_after_contact_s"]
                     + ["al_temperature_%g_to_%g_um_below_k" % (lo * 1e6, hi * 1e6) for lo, hi in BANDS_M]
                     + ["plastic_work_over_ke0_at_60ns", "viscous_dissipation_over_ke0_at_60ns", "kinetic_energy_over_ke0_at_60ns"])
        for v, c, run in runs:
            out.writerow([v, c, "2e-08"] + ["%.0f" % x for x in depth_profile(run, c, 20e-9)]
                         + ["%.3f" % x for x in ledger(run, 60e-9)])
    with open("interface_measures.csv", "w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(["speed_m_per_s", "particles_per_diameter", "time_after_contact_s", "interface_area_over_a0"]
                     + ["al_plastic_strain_above_%g_area_over_a0" % g for g in STRAINS]
                     + ["al_temperature_above_%g_k_area_over_a0" % g for g in TEMPERATURES]
                     + ["steel_max_plastic_strain", "steel_max_temperature_k", "al_max_temperature_k",
                       ] + ["al_max_layer_%gum_temperature_k" % (r * 1e6) for r in LAYERS_M]
                     + ["al_max_layer_%gum_plastic_strain" % (r * 1e6) for r in LAYERS_M])
        for after in (20e-9, 40e-9):
            for v, c, run in runs:
                m = measure(run, c, after)
                n = len(LAYERS_M)
                out.writerow([v, c, "%.0e" % after] + ["%.2f" % x for x in m[:-2 - 2 * n]]
                             + ["%.0f" % x for x in m[-2 - 2 * n:-n]] + ["%.2f" % x for x in m[-n:]])


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
