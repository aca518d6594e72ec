#!/usr/bin/python3
"""Figures of a softcrystal run folder (PNG beside the CSV files).

  plots.py dem|em FOLDER
  plots.py report FOLDER
  plots.py table-convergence FILE.csv
  plots.py contact-curves TABLE.csv
  plots.py bands FOLDER        (the bands stage: dispersion per state, gap map)
  plots.py overview FOLDER OUT.png   (README: an FE-crystal run folder's crystal
                               before and after, beside FE, DEM, minimiser)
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


def run_name(path):
    """The run a figure belongs to: a stage folder (dem/, or dem.partial/ while
    the stage writes) is named after the run folder holding it."""
    path = path.resolve()
    name = path.name[:-len(".partial")] if path.name.endswith(".partial") else path.name
    return path.parent.name if name in ("dem", "em", "dem-pair", "em-pair", "fe-crystal", "bands") else name


def comparison_rows(path):
    """comparison.csv (pipeline/comparison.h) as columns of floats, an empty
    field (a stage that did not run, a difference below 1 % strain) NaN."""
    rows = list(csv.DictReader(open(path)))
    return {name: [float(r[name]) if r[name] else float("nan") for r in rows] for name in rows[0]}


def has(values, name):
    """Whether a comparison column holds any value (the pair-law columns are
    empty unless the stages dem-pair, em-pair ran beside a multi-contact model)."""
    return name in values and any(v == v for v in values[name])


# One colour per run in both panels of the comparison.
COMPARISON_COLOURS = {"fe": "C0", "dem": "C1", "em": "C2", "dem_pair": "C3", "em_pair": "C4"}


def plot_comparison_stresses(ax, values):
    """The FE crystal's, the DEM's and the minimiser's stress against strain
    (the pair-law runs dashed, where they ran)."""
    for name, label in (("fe_kPa", "FE crystal"), ("dem_kPa", "DEM"), ("em_kPa", "energy minimisation"),
                        ("dem_pair_kPa", "DEM, pair law"), ("em_pair_kPa", "minimisation, pair law")):
        if has(values, name):
            style = "-o" if name == "fe_kPa" else "--" if "pair" in name else "-"
            ax.plot(values["strain"], values[name], style, ms=3, label=label,
                    color=COMPARISON_COLOURS[name.rsplit("_", 1)[0]])
    ax.set_ylabel("nominal stress [kPa]"); ax.grid(alpha=0.3); ax.legend(fontsize=8)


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
    values = comparison_rows(folder)
    fig, (ax, dx) = plt.subplots(2, 1, figsize=(6, 6.4), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    plot_comparison_stresses(ax, values)
    ax.set_title(folder.parent.name + ": FE against DEM and minimiser (loading)")
    for name, label in (("dem_vs_fe", "(DEM - FE) / FE"), ("em_vs_fe", "(minimiser - FE) / FE"),
                        ("dem_pair_vs_fe", "DEM, pair law"), ("em_pair_vs_fe", "minimiser, pair law")):
        if has(values, name):
            dx.plot(values["strain"], [100 * v for v in values[name]], "--" if "pair" in name else "-",
                    label=label, color=COMPARISON_COLOURS[name[:-len("_vs_fe")]])
    dx.axhline(0, color="k", lw=0.6); dx.set_xlabel("nominal strain"); dx.set_ylabel("difference [%]")
    dx.grid(alpha=0.3); dx.legend(fontsize=8)
    fig.tight_layout(); fig.savefig(folder.with_suffix(".png"), dpi=110)
    sys.exit(0)

if kind == "overview":
    # The README's picture: the FE crystal undeformed and at its largest
    # strain (disks from the snapshot CSVs), beside the stress-strain curves
    # of the FE crystal, the DEM and the minimiser (comparison.csv).
    from matplotlib.patches import Circle
    snapshots = folder / "fe-crystal" / "snapshots"
    last = sorted(snapshots.glob("eps*.csv"))[-1]
    fig = plt.figure(figsize=(11, 3.9))
    grid = fig.add_gridspec(1, 3, width_ratios=[1, 1, 1.35])
    colours = {}
    for k, (path, title) in enumerate(((snapshots / "initial.csv", "undeformed"),
                                       (last, "strain 0.%s (FE)" % last.stem[3:]))):
        ax = fig.add_subplot(grid[0, k])
        disks = list(csv.DictReader(l for l in open(path) if not l.startswith("#")))
        for d in disks:
            colour = colours.setdefault(d["material"], "C%d" % len(colours))
            ax.add_patch(Circle((float(d["x_mm"]), float(d["y_mm"])), float(d["radius_mm"]),
                                facecolor=colour, edgecolor="k", lw=0.3))
        if k == 0:  # both panels at the undeformed crystal's scale
            limits = ((min(float(d["x_mm"]) - float(d["radius_mm"]) for d in disks),
                       max(float(d["x_mm"]) + float(d["radius_mm"]) for d in disks)),
                      (min(float(d["y_mm"]) - float(d["radius_mm"]) for d in disks),
                       max(float(d["y_mm"]) + float(d["radius_mm"]) for d in disks)))
        ax.set_xlim(*limits[0]); ax.set_ylim(*limits[1])
        ax.set_aspect("equal"); ax.set_xticks([]); ax.set_yticks([]); ax.set_title(title)
    ax = fig.add_subplot(grid[0, 2])
    plot_comparison_stresses(ax, comparison_rows(folder / "comparison.csv"))
    ax.set_xlabel("nominal strain"); ax.set_title(folder.name + ": stress-strain (loading)")
    fig.tight_layout(); fig.savefig(sys.argv[3], dpi=90)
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

if kind == "study-gaps":
    # A study's band gaps (pipeline/study_command.cc): the gap edges of each
    # listed state against the first swept parameter.
    path = folder
    rows = list(csv.DictReader(open(path)))
    swept = list(rows[0].keys())[1]
    states = list(dict.fromkeys(r["state"] for r in rows))
    fig, axes = plt.subplots(1, len(states), figsize=(4 * len(states), 4), squeeze=False)
    for ax, state in zip(axes.flat, states):
        for cell, colour in (("centre", "tab:blue"), ("periodic", "tab:red")):
            pts = [r for r in rows if r["state"] == state and r["cell"] == cell]
            for i, r in enumerate(pts):
                x = float(r[swept])
                ax.plot([x, x], [float(r["lower"]), float(r["upper"])], "-", color=colour, lw=4,
                        alpha=0.5, label=f"{cell} cell" if i == 0 else None)
        ax.set_xlabel(swept); ax.set_ylabel("complete gaps, w A / (2 pi c)")
        ax.set_title(state); ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.tight_layout(); fig.savefig(path.with_suffix(".png"), dpi=110)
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

if kind == "bands":
    # The bands stage (pipeline/bands_stage.cc): per listed state the
    # dispersion along the path with the complete gaps shaded and the cell
    # beside it (thesis fig. 6.2); the gap edges against strain (gap map).
    from matplotlib.patches import Circle
    gaps = list(csv.DictReader(open(folder / "gaps.csv")))
    states = {(r["state"], r["cell"]): r for r in csv.DictReader(open(folder / "states.csv"))}
    for state_dir in sorted(p for p in folder.iterdir() if p.is_dir()):
        for cell in ("centre", "periodic"):
            suffix = "" if cell == "centre" else "_" + cell
            disp = state_dir / f"dispersion{suffix}.csv"
            if not disp.exists():
                continue
            data = list(csv.DictReader(open(disp)))
            branches = sorted((k for k in data[0] if k.startswith("w") and k[1:].isdigit()),
                              key=lambda k: int(k[1:]))
            s = [float(r["s_per_mm"]) for r in data]
            fig, (ax, axc) = plt.subplots(1, 2, figsize=(9, 4.2), gridspec_kw={"width_ratios": [2, 1]})
            for b in branches:
                ax.plot(s, [float(r[b]) for r in data], "k-", lw=0.9)
            for g in gaps:
                if g["state"] == state_dir.name and g["cell"] == cell:
                    ax.axhspan(float(g["lower"]), float(g["upper"]), color="tab:blue", alpha=0.25)
            ticks = [(float(r["s_per_mm"]), r["label"]) for r in data if r["label"] != "-"]
            ax.set_xticks([t[0] for t in ticks])
            ax.set_xticklabels(["Γ" if t[1] == "Gamma" else t[1] for t in ticks])
            for t in ticks:
                ax.axvline(t[0], color="0.7", lw=0.6)
            ax.set_xlim(s[0], s[-1]); ax.set_ylim(bottom=0)
            # Branches of the stiff (hard-hard) contacts sit orders of
            # magnitude above the others: show the soft ones, say so.
            tops = sorted(max(float(r[b]) for r in data) for b in branches)
            median = tops[len(tops) // 2]
            soft = [t for t in tops if t <= 5 * median]
            if len(soft) < len(tops):
                ax.set_ylim(0, 1.15 * soft[-1])
                ax.text(0.99, 0.99, f"{len(tops) - len(soft)} stiff branches above (to {tops[-1]:.3g})",
                        transform=ax.transAxes, ha="right", va="top", fontsize=7)
            ax.set_ylabel("normalised frequency w A / (2 pi c)")
            strain = states.get((state_dir.name, cell), {}).get("strain", "?")
            ax.set_title(f"{state_dir.name} ({cell} cell, strain {strain})")
            rows = list(csv.DictReader(open(state_dir / f"cell{suffix}.csv")))
            t = [(float(r["x_mm"]), float(r["y_mm"])) for r in rows if r["kind"] in ("t1", "t2")]
            parts = [r for r in rows if r["kind"] == "particle"]
            for i in (-1, 0, 1):
                for j in (-1, 0, 1):
                    ox, oy = i * t[0][0] + j * t[1][0], i * t[0][1] + j * t[1][1]
                    for r in parts:
                        colour = "tab:orange" if r["species"] == "0" else "tab:grey"
                        axc.add_patch(Circle((float(r["x_mm"]) + ox, float(r["y_mm"]) + oy),
                                             float(r["radius_mm"]), fc=colour,
                                             alpha=0.9 if (i, j) == (0, 0) else 0.25, ec="k", lw=0.4))
            x0, y0 = float(parts[0]["x_mm"]), float(parts[0]["y_mm"])
            for v, name in zip(t, ("t1", "t2")):
                axc.annotate("", (x0 + v[0], y0 + v[1]), (x0, y0), arrowprops=dict(arrowstyle="->"))
                axc.text(x0 + v[0], y0 + v[1], name, fontsize=8)
            axc.set_aspect("equal"); axc.autoscale_view(); axc.set_axis_off()
            axc.set_title("cell (its images faint)", fontsize=9)
            fig.tight_layout(); fig.savefig(state_dir / f"dispersion{suffix}.png", dpi=110)
            plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    colours = {("centre", "loading"): "tab:blue", ("centre", "unloading"): "tab:cyan",
               ("periodic", "loading"): "tab:red", ("periodic", "unloading"): "tab:orange"}
    seen = set()
    for g in gaps:
        if not g["state"].startswith("inc"):
            continue
        phase = states[(g["state"], g["cell"])]["phase"]
        key = (g["cell"], phase)
        x = float(g["strain"])
        ax.plot([x, x], [float(g["lower"]), float(g["upper"])], "-", color=colours[key], lw=1.5,
                alpha=0.6, label=None if key in seen else f"{key[0]} cell, {key[1]}")
        seen.add(key)
    ax.set_yscale("log") # the soft contacts' gaps and the stiff pairs' on one figure
    ax.set_xlabel("nominal strain"); ax.set_ylabel("complete gaps, w A / (2 pi c)")
    ax.set_title(f"gap map: {run_name(folder)}"); ax.grid(alpha=0.3, which="both")
    if seen:
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no complete gap at any increment", transform=ax.transAxes, ha="center")
    fig.tight_layout(); fig.savefig(folder / "gap_map.png", dpi=110)
    sys.exit(0)

if kind == "report":
    # DEM and minimiser stress-strain curves of a pipeline folder, on one plot.
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for stage, label in (("dem", "DEM"), ("em", "energy minimisation"), ("dem-pair", "DEM, pair law"),
                         ("em-pair", "minimisation, pair law"), ("fe-crystal", "FE crystal")):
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
ax.set_title(f"{kind.upper()}: {run_name(folder)}"); ax.grid(alpha=0.3); ax.legend()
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
