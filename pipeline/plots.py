#!/usr/bin/python3
"""Figures of a softcrystal run folder (PNG beside the CSV files).

  plots.py dem|em FOLDER
  plots.py report FOLDER
  plots.py table-convergence FILE.csv
  plots.py contact-curves TABLE.csv
writes stress_strain.png (loading and unloading), shape_factor.png (the
probability density of the Voronoi shape factor against the loading step,
like the thesis's figure 5.4, with the square/pentagon/hexagon values) and
pair_fraction.png."""
import csv, sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

kind, folder = sys.argv[1], Path(sys.argv[2])

if kind == "convergence":
    # Error against run time of one stage's runs (pipeline/convergence.h).
    path = folder
    rows = list(csv.DictReader(open(path)))
    fig, ax = plt.subplots(figsize=(6, 4))
    for r in rows:
        t, e = float(r["wall_s"]), max(float(r["rms_rel_error"]), 1e-7)
        ax.loglog(t, e, "o")
        ax.annotate(r["run"], (t, e), fontsize=8)
    ax.set_xlabel("wall time [s]"); ax.set_ylabel("rms stress error / peak stress")
    ax.set_title(path.stem + ": error against run time"); ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout(); fig.savefig(path.with_suffix(".png"), dpi=110)
    sys.exit(0)

if kind == "comparison":
    # FE crystal, DEM and minimiser on the same axes (pipeline/comparison.h).
    rows = list(csv.DictReader(open(folder)))
    def values(name):
        return [float(r[name]) if r[name] else float("nan") for r in rows]
    strain = values("strain")
    fig, (ax, dx) = plt.subplots(2, 1, figsize=(6, 6.4), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    for name, label in (("fe_kPa", "FE crystal"), ("dem_kPa", "DEM"), ("em_kPa", "energy minimisation")):
        ax.plot(strain, values(name), "-o" if name == "fe_kPa" else "-", ms=3, label=label)
    ax.set_ylabel("nominal stress [kPa]"); ax.grid(alpha=0.3); ax.legend(fontsize=8)
    ax.set_title(folder.parent.name + ": FE against DEM and minimiser (loading)")
    for name, label in (("dem_vs_fe", "(DEM - FE) / FE"), ("em_vs_fe", "(minimiser - FE) / FE")):
        dx.plot(strain, [100 * v for v in values(name)], label=label)
    dx.axhline(0, color="k", lw=0.6); dx.set_xlabel("nominal strain"); dx.set_ylabel("difference [%]")
    dx.grid(alpha=0.3); dx.legend(fontsize=8)
    fig.tight_layout(); fig.savefig(folder.with_suffix(".png"), dpi=110)
    sys.exit(0)

if kind == "study":
    # Study summary: each metric against the first swept parameter.
    path = folder
    rows = list(csv.DictReader(open(path)))
    swept = list(rows[0].keys())[1]
    x = [float(r[swept]) for r in rows]
    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5))
    for ax, (key, label) in zip(axes.flat, (("peak_stress_kPa", "peak stress [kPa]"),
                                          ("pair_fraction_at_max_strain", "pair fraction at max strain"),
                                          ("stress_drops", "stress drops"),
                                          ("reversibility_rms_per_lattice_constant", "reversibility (rms / a)"))):
        pts = [(xi, float(r[key])) for xi, r in zip(x, rows) if r[key] not in ("", "-1")]
        if pts:
            ax.plot(*zip(*pts), "o-")
        ax.set_xlabel(swept); ax.set_ylabel(label); ax.grid(alpha=0.3)
    fig.suptitle(path.parent.name); fig.tight_layout(); fig.savefig(path.with_suffix(".png"), dpi=110)
    sys.exit(0)

if kind == "contact-curves":
    # Every FE row of a contact table: its curve (points) and the fitted law
    # (line), like the thesis's figure 5.6.  Identical pairs come from the
    # wall run: F_pair(d) = F_wall(d / 2).
    table = folder
    lines = [l for l in open(table) if not l.startswith("#")]
    rows = list(csv.DictReader(lines))
    fe = [r for r in rows if r["source"].startswith("fe:") and "curve=" in r["source"]]
    if not fe:
        sys.exit(0)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for r in fe:
        curve = table.parent / r["source"].split("curve=")[1]
        pts = list(csv.DictReader(l for l in open(curve) if not l.startswith("#")))
        scale = 2.0 if "F_pair(d)=F_wall(d/2)" in r["source"] else 1.0
        d = [scale * float(p["overlap_mm"]) for p in pts]
        f = [float(p["force_N"]) for p in pts]
        k1, k2, alpha = float(r["k1"]), float(r["k2"]), float(r["alpha"])
        label = f'{r["material_a"]} {r["radius_a_mm"]} - {r["material_b"]} {r["radius_b_mm"]}'
        ax = axes[1] if max(f) > 100 else axes[0]
        line, = ax.plot(d, [k1 * x + k2 * x ** alpha for x in d], "-", lw=1)
        ax.plot(d, f, "o", ms=3, color=line.get_color(),
                label=f"{label}: k1={k1:.4g} k2={k2:.4g} alpha={alpha:.3g}")
    for ax, title in zip(axes, ("soft contacts", "hard contacts")):
        ax.set_xlabel("overlap [mm]"); ax.set_ylabel("force [N]"); ax.set_title(title)
        ax.grid(alpha=0.3); ax.legend(fontsize=6)
    fig.tight_layout(); fig.savefig(table.parent / (table.stem + "-curves.png"), dpi=110)
    sys.exit(0)

if kind == "table-convergence":
    # FE contact cells of a table: force error against the finest mesh level
    # (largest of the three overlaps) against run time.
    path = folder
    rows = list(csv.DictReader(open(path)))
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for cell in dict.fromkeys(r["cell"] for r in rows):
        pts = [(float(r["wall_s"]), max(float(r["rel_error_3"]), 1e-7)) for r in rows
               if r["cell"] == cell and float(r["rel_error_3"]) > 0]
        if pts:
            ax.loglog(*zip(*pts), "o-", label=cell)
    ax.axhline(0.01, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("wall time [s]"); ax.set_ylabel("force error at delta max (vs finest)")
    ax.set_title("contact-table FE cells: error against run time"); ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7); fig.tight_layout(); fig.savefig(path.with_suffix(".png"), dpi=110)
    sys.exit(0)

if kind == "report":
    # DEM and minimiser stress-strain curves of a pipeline folder, on one plot.
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for stage, label in (("dem", "DEM"), ("em", "energy minimisation"), ("fe-crystal", "FE crystal")):
        path = folder / stage / "stress_strain.csv"
        if not path.exists():
            continue
        data = list(csv.DictReader(open(path)))
        for phase, style in (("loading", "-"), ("unloading", "--")):
            pts = [(float(r["strain"]), float(r["stress_kPa"])) for r in data if r["phase"] == phase]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], style, label=f"{label} ({phase})")
    ax.set_xlabel("nominal strain"); ax.set_ylabel("nominal stress [kPa]")
    ax.set_title(folder.name); ax.grid(alpha=0.3); ax.legend(fontsize=8)
    fig.tight_layout(); fig.savefig(folder / "stress_strain.png", dpi=110)
    sys.exit(0)

rows = list(csv.DictReader(open(folder / "stress_strain.csv")))

def column(name, phase=None):
    return [float(r[name]) for r in rows if phase is None or r["phase"] == phase]

fig, ax = plt.subplots(figsize=(5.5, 4))
for phase, style in (("loading", "-"), ("unloading", "--")):
    if any(r["phase"] == phase for r in rows):
        ax.plot(column("strain", phase), column("stress_kPa", phase), style, label=phase)
ax.set_xlabel("nominal strain"); ax.set_ylabel("nominal stress [kPa]")
ax.set_title(f"{kind.upper()}: {folder.name}"); ax.grid(alpha=0.3); ax.legend()
fig.tight_layout(); fig.savefig(folder / "stress_strain.png", dpi=110); plt.close(fig)

fig, ax = plt.subplots(figsize=(5.5, 3.5))
ax.plot(range(len(rows)), column("pair_fraction"))
ax.set_xlabel("output step (loading, then unloading)"); ax.set_ylabel("pair fraction")
ax.set_ylim(-0.02, 1.02); ax.grid(alpha=0.3)
fig.tight_layout(); fig.savefig(folder / "pair_fraction.png", dpi=110); plt.close(fig)

shape = folder / "shape_factor.csv"
if shape.exists():
    data = list(csv.DictReader(open(shape)))
    steps = sorted({int(r["step"]) for r in data})
    zetas = sorted({float(r["zeta"]) for r in data})
    grid = [[0.0] * len(steps) for _ in zetas]
    strain_of = {}
    index = {z: k for k, z in enumerate(zetas)}
    for r in data:
        grid[index[float(r["zeta"])]][int(r["step"])] = float(r["probability"])
        strain_of[int(r["step"])] = float(r["strain"])
    fig, ax = plt.subplots(figsize=(6, 4))
    cs = ax.contourf(steps, zetas, grid, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="probability density")
    for value, name in ((1.273, "square"), (1.156, "pentagon"), (1.103, "hexagon")):
        ax.axhline(value, color="w", lw=0.8, ls=":")
        ax.text(steps[-1], value, " " + name, fontsize=7, va="center")
    ticks = steps[:: max(1, len(steps) // 6)]
    ax.set_xticks(ticks); ax.set_xticklabels([f"{strain_of[s]:.2f}" for s in ticks])
    ax.set_xlabel("strain (loading, then unloading)"); ax.set_ylabel("shape factor zeta")
    fig.tight_layout(); fig.savefig(folder / "shape_factor.png", dpi=110); plt.close(fig)
