"""Figure `layer_gate_convergence.png` (sessions 25-26, issue 13; EXPLORATORY): left, the largest
temperature of the aluminium at the interface within 20 ns of contact without bonds (point value
and layer means over 1/2/3 um) against resolution, from `interface_measures.csv`; right, the
bracket of v_cr of the layer gates against resolution (1 um at 600 K and 2 um at 540 K, from
`temperature_gate.csv`: the slowest deposit and the fastest rebound below it), and as crosses the
rebounds faster than that deposit (below 560 m/s).

    python3 layer_gate_convergence.py
"""
import csv
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

measures = [r for r in csv.DictReader(open("interface_measures.csv")) if r["time_after_contact_s"] == "2e-08"]
gate = list(csv.DictReader(open("temperature_gate.csv")))

fig, (a, b) = plt.subplots(1, 2, figsize=(11, 5))
for speed, style in (("455", "-"), ("505", "--")):
    rows = sorted((r for r in measures if r["speed_m_per_s"] == speed), key=lambda r: int(r["particles_per_diameter"]))
    cells = [int(r["particles_per_diameter"]) for r in rows]
    for col, label, colour in (("al_max_temperature_k", "point", "k"), ("al_max_layer_1um_temperature_k", "1 µm", "C0"),
                               ("al_max_layer_2um_temperature_k", "2 µm", "C1"), ("al_max_layer_3um_temperature_k", "3 µm", "C2")):
        a.plot(cells, [float(r[col]) for r in rows], style, marker="o", color=colour, label="%s, %s m/s" % (label, speed))
a.set_xlabel("particles per diameter")
a.set_ylabel("largest interface temperature (K)")
a.set_title("no bonds: interface temperature of the aluminium")
a.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.15))

for radius, threshold, colour, label in (("1e-06", "600.0", "C0", "1 µm layer, 600 K"), ("2e-06", "540.0", "C1", "2 µm layer, 540 K")):
    rows = [r for r in gate if r["average_radius_m"] == radius and r["activation_threshold_k"] == threshold
            and r["thermal_softening"] == "false" and r["changed"] == ""]
    points = []
    for cells in sorted({int(r["particles_per_diameter"]) for r in rows}):
        runs = [(float(r["speed_m_per_s"]), r["outcome"] == "deposited") for r in rows if int(r["particles_per_diameter"]) == cells]
        above = min((v for v, d in runs if d), default=None)
        below = max((v for v, d in runs if not d and above is not None and v < above), default=None)
        if above is not None and below is not None:
            points.append((cells, below, above))
    cells = [p[0] for p in points]
    mid = [0.5 * (p[1] + p[2]) for p in points]
    err = [0.5 * (p[2] - p[1]) for p in points]
    b.errorbar(cells, mid, yerr=err, marker="o", capsize=4, color=colour, label=label)
    # rebounds faster than the slowest deposit (a rebound band above v_cr), up to 560 m/s
    band = [(int(r["particles_per_diameter"]), float(r["speed_m_per_s"])) for r in rows if r["outcome"] != "deposited"
            and any(p[0] == int(r["particles_per_diameter"]) and p[2] < float(r["speed_m_per_s"]) < 560 for p in points)]
    if band:
        b.plot([c for c, _ in band], [v for _, v in band], "x", color=colour, ms=8, label=label + ": rebounds above v_cr")
b.axhline(480, color="grey", ls=":", label="A−R v_cr 480 m/s (Wu et al. 2006)")
b.set_xlabel("particles per diameter")
b.set_ylabel("v_cr (m/s): slowest deposit / fastest rebound below")
b.set_title("layer temperature gates: lower end")
b.legend(fontsize=7, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.15))
fig.tight_layout()
fig.savefig("layer_gate_convergence.png", dpi=120)
