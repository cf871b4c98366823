"""Plots of the sweeps' tables (`trisect sweep`), one PNG per sweep, and the figure files the
reports share (`trisect bench paper` too): written through an atomic group, so that an
interrupted run leaves none of them."""
from __future__ import annotations

from pathlib import Path

from trisect.outputs import AtomicGroup

DPI = 120


def pyplot():
    """matplotlib.pyplot on the file-only backend, imported only when plotting (slow)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


class FigureFiles:
    """Saves figures as PNG files in one directory through an atomic group (every plot or
    none) and keeps their final paths."""

    def __init__(self, out: Path, group: AtomicGroup) -> None:
        self.out, self.group, self.files = out, group, []

    def save(self, fig, name: str) -> None:
        fig.tight_layout()
        fig.savefig(self.group.path(self.out / name), dpi=DPI)
        pyplot().close(fig)
        self.files.append(self.out / name)


def sweep_plots(tables: dict[str, list[dict]], out: Path, group: AtomicGroup) -> list[Path]:
    """Write the plots of `tables` into `out` (through `group`); returns their final paths."""
    plt = pyplot()
    figures = FigureFiles(out, group)
    save = figures.save

    def log2_plot(rows, xlabel, key, ylabel, title, name, right=(), right_label="", right_ylim=None, x=None):
        """One series over a log2 x axis; `right` = (key, label) series on a twin axis."""
        xs = [x(r) for r in rows] if x else [int(r["point"]) for r in rows]
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot(xs, [r[key] for r in rows], "o-")
        ax.set_xscale("log", base=2)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        if right:
            ax2 = ax.twinx()
            for i, ((k, label), style) in enumerate(zip(right, ("s--", "^--"))):
                ax2.plot(xs, [r[k] for r in rows], style, color=f"C{1 + i}", label=label)
            if right_ylim:
                ax2.set_ylim(*right_ylim)
            ax2.set_ylabel(right_label)
            ax2.legend(loc="best", fontsize=8)
        ax.set_title(title)
        save(fig, name)

    if "threads" in tables:
        log2_plot(tables["threads"], "threads in flight", "fps", "fps", "latency hiding: fps vs threads",
                  "sweep_threads.png", right=(("iu", "IU util"), ("tu", "TU util")),
                  right_label="utilization", right_ylim=(0, 1.05))
    if "cache" in tables:
        log2_plot(tables["cache"], "total cache size (KiB: node + index + vertex)", "mb_s", "external MB/s",
                  "bandwidth vs cache size", "sweep_cache.png", x=lambda r: int(r["point"]) / 1024)
    if "stack" in tables:
        rows = tables["stack"]
        has_norm = all(r["norm"] is not None for r in rows)
        log2_plot(rows, "on-chip entries per thread stack", "mb_s", "external MB/s",
                  "stack spills vs stack SRAM", "sweep_stack.png",
                  right=(("norm", "norm. fps/mm²"),) if has_norm else (), right_label="normalized fps/mm²")
    if "units" in tables:
        rows = tables["units"]
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for bus in sorted({r["point"].split("@")[1] for r in rows}):
            rr = [r for r in rows if r["point"].endswith("@" + bus)]
            ax.plot([int(r["point"].split("@")[0]) for r in rr], [r["fps"] for r in rr], "o-", label=f"bus {bus}")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("ray tracing units sharing one bus")
        ax.set_ylabel("fps")
        ax.legend()
        ax.set_title("fps vs units (bandwidth saturation)")
        save(fig, "sweep_units.png")
    for w, title in (("scenes", "fps vs scene size (six scenes)"),
                     ("tessellation", "fps vs triangles, one surface tessellated finer")):
        rows = tables.get(w)
        if not rows:
            continue
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot([r["triangles"] for r in rows], [r["fps"] for r in rows], "o-" if w == "tessellation" else "o")
        if w == "scenes":
            for r in rows:
                ax.annotate(r["point"], (r["triangles"], r["fps"]), fontsize=8)
        ax.set_xscale("log")
        ax.set_xlabel("triangles (log)")
        ax.set_ylabel("fps")
        ax.set_title(title)
        save(fig, f"sweep_{w}.png")
    for w in ("fold", "packet"):
        if w in tables:
            rows = tables[w]
            fig, ax = plt.subplots(figsize=(5, 3.2))
            ax.bar([r["point"] for r in rows], [r["fps"] for r in rows])
            ax.set_xlabel(w)
            ax.set_ylabel("fps")
            ax.set_title(f"fps vs {w}")
            save(fig, f"sweep_{w}.png")
    return figures.files
