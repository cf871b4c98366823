"""The sweep plots: FP-unit pipeline depth (sweep.png) and whole-IU depth (iu_depth.png)."""
from __future__ import annotations

from pathlib import Path

from trisect.outputs import atomic_path


def pyplot():
    """matplotlib.pyplot on the Agg backend, imported when a plot is drawn (it is slow to import)."""
    import matplotlib  # slow to import: only when a plot is drawn
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_depth(depth: dict, png: Path) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    pts = depth["points"]
    ax.plot([p["area_um2"] / 1e6 for p in pts], [p["fmax_mhz"] for p in pts], "o")
    by_area = sorted(pts, key=lambda p: p["area_um2"])
    for i, p in enumerate(by_area):
        # left of the point when the next one to the right would sit on the label
        nxt = by_area[i + 1] if i + 1 < len(by_area) else None
        crowded = nxt is not None and (nxt["area_um2"] - p["area_um2"]) < 0.035e6 and \
            abs(nxt["fmax_mhz"] - p["fmax_mhz"]) < 8
        ax.annotate(f"{p['add_stages']}/{p['mul_stages']}/{p['rec_stages']}, L={p['latency']}",
                    (p["area_um2"] / 1e6, p["fmax_mhz"]), fontsize=8, textcoords="offset points",
                    xytext=(-4, 3) if crowded else (4, 3), ha="right" if crowded else "left")
    ax.axhline(100, color="tab:red", ls="--", lw=0.8, label="100 MHz (target)")
    ax.axhline(200, color="tab:green", ls=":", lw=0.8, label="200 MHz (aim)")
    ax.axvline(0.5, color="tab:gray", ls="--", lw=0.8, label="0.5 mm$^2$ (target)")
    ax.set_xlabel("IU standard-cell area (mm$^2$)")
    ax.set_ylabel("Fmax (MHz)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(f"{depth['config']}: pipeline depth add/mul/rec stages, latency L "
                 f"({depth['library']})", fontsize=9)
    fig.tight_layout()
    with atomic_path(png) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def plot_sweep(sweep: dict, png: Path) -> None:
    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    units = sorted({p["unit"] for p in sweep["points"]})
    for u in units:
        pts = sorted((p for p in sweep["points"] if p["unit"] == u), key=lambda p: p["stages"])
        ax1.plot([p["stages"] for p in pts], [p["fmax_mhz"] for p in pts], "o-", label=u)
        ax2.plot([p["area_um2"] for p in pts], [p["fmax_mhz"] for p in pts], "o-", label=u)
        for p in pts:
            ax2.annotate(str(p["stages"]), (p["area_um2"], p["fmax_mhz"]), fontsize=8,
                         textcoords="offset points", xytext=(3, 3))
    ax1.set_xlabel("pipeline stages (Stages parameter)")
    ax1.set_ylabel("Fmax (MHz)")
    ax1.set_xticks(sorted({p["stages"] for p in sweep["points"]}))
    ax2.set_xlabel("area (um$^2$)")
    ax2.set_ylabel("Fmax (MHz)")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle(f"FP unit pipeline depth vs clock and area ({sweep['library']}, typical corner)")
    fig.tight_layout()
    with atomic_path(png) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
