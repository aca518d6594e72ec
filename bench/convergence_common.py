"""Helpers shared by the error-against-run-time benchmarks: run a softcrystal
subcommand on a scene with overrides, compare stress-strain curves on a
common strain grid (loading and unloading branches separately, relative to
the reference's peak stress), write the CSV and the PNG."""
import csv, os, re, subprocess, sys, tempfile, time
from pathlib import Path

root = Path(__file__).resolve().parent.parent
exe = root / "build" / "pipeline" / "softcrystal"


def workspace(scene_path, quick):
    if not exe.exists():
        sys.exit("error: bench: build first (scripts/build)")
    work = Path(tempfile.mkdtemp(prefix="softcrystal_conv_"))
    for name in ("materials.prm", "published-table.csv"):
        (work / name).write_text((root / "scenes" / name).read_text())
    base = Path(scene_path).read_text()
    if quick:
        base += "\nsubsection Crystal\n set nx = 4\n set ny = 5\nend\n"
    return work, base


def run(work, base, command, label, overrides):
    """Runs `softcrystal command` on base + overrides; returns (seconds, rows)."""
    scene = work / (re.sub(r"\W+", "_", label) + ".prm")
    scene.write_text(base + "\n" + overrides)
    folder = work / (scene.stem + "_" + command)
    start = time.time()
    subprocess.run([str(exe), command, str(scene), "--out", str(folder), "--no-pictures"],
                   check=True, capture_output=True, env=dict(os.environ, CI="1"))
    return time.time() - start, list(csv.DictReader(open(folder / "stress_strain.csv")))


def _branch(rows, phase):
    return sorted((float(r["strain"]), float(r["stress_kPa"])) for r in rows if r["phase"] == phase)


def _interp(pts, x):
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if x0 <= x <= x1:
            return y0 if x1 == x0 else y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return pts[-1][1] if x > pts[-1][0] else pts[0][1]


def curve_error(rows, reference):
    """(rms, max) of |stress - reference| / reference peak over both branches."""
    scale = max(float(r["stress_kPa"]) for r in reference)
    errors = []
    for phase in ("loading", "unloading"):
        ref, cur = _branch(reference, phase), _branch(rows, phase)
        if len(ref) < 2 or len(cur) < 2:
            continue
        top = min(ref[-1][0], cur[-1][0])
        errors += [abs(_interp(cur, top * k / 200) - _interp(ref, top * k / 200)) / scale
                   for k in range(201)]
    return (sum(e * e for e in errors) / len(errors)) ** 0.5, max(errors)


def write(out, name, header, results, title):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / f"{name}.csv", "w") as f:
        f.write(header + "\n")
        for r in results:
            f.write(",".join(str(v) for v in r) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        for r in results:
            label, seconds, rms = r[0], r[-3], r[-2]
            ax.loglog(seconds, max(rms, 1e-7), "o")
            ax.annotate(label, (seconds, max(rms, 1e-7)), fontsize=7)
        ax.set_xlabel("wall time [s]"); ax.set_ylabel("rms stress error / peak stress")
        ax.set_title(title); ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout(); fig.savefig(out / f"{name}.png", dpi=120)
    except ImportError:
        print("matplotlib missing: no PNG")
    print("written:", out / f"{name}.csv", "and .png")
