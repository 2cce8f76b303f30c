#!/usr/bin/python3
"""Charts `brickray bench regions`' CSV: four panels against the skip-map region size (frame
time, samples per ray, skip-map memory, rebuild time), one line per skipping method.
usage: bench/plot_regions.py REGIONS.csv OUT.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

from bench_csv import METHOD_COLORS, METHOD_MARKERS, read_bench_csv, save_chart  # noqa: E402

# (column, y label, log scale, scale of the value, maps only: method none needs no skip maps, so
# its memory and rebuild are not drawn)
PANELS = [("median_ms", "frame time, median (ms, log scale)", True, 1.0, False),
          ("samples_per_ray", "samples per ray (log scale)", True, 1.0, False),
          ("skipmap_bytes", "skip-map memory (KiB, log scale)", True, 1.0 / 1024.0, True),
          ("rebuild_ms", "skip-map rebuild, median (ms, log scale)", True, 1.0, True)]


def log_subs(ax):
    """Ticks at 1, 2 and 5 per decade where the data span under two decades (else only powers of
    ten), so that a narrow log axis still has labelled ticks."""
    lo, hi = ax.dataLim.intervaly
    return (1.0, 2.0, 5.0) if hi < 100 * lo else (1.0,)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    header, rows = read_bench_csv(sys.argv[1])
    methods = list(dict.fromkeys(r["method"] for r in rows))
    regions = sorted({int(r["region"]) for r in rows})
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ax, (column, label, log, scale, maps_only) in zip(axes.flat, PANELS):
        for m in (m for m in methods if not (maps_only and m == "none")):
            pts = sorted((int(r["region"]), float(r[column]) * scale) for r in rows if r["method"] == m)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=METHOD_MARKERS.get(m, "o"), markersize=7,
                    fillstyle="none", color=METHOD_COLORS.get(m, "k"), label=m)
        ax.set_xscale("log", base=2)
        ax.set_xticks(regions, [str(r) for r in regions])
        ax.minorticks_off()
        if log:
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=log_subs(ax)))
            ax.yaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
            ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set(xlabel="region edge (voxels)", ylabel=label)
        ax.grid(True, which="both", alpha=0.3)
    # One legend for the four panels, under the title, where it covers no line.
    fig.suptitle(f'Region size sweep: {rows[0]["dataset"]} (bricks of 32)', y=0.995)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.962), ncol=len(labels), fontsize=8)
    save_chart(fig, sys.argv[2], header, dpi=90, top=0.95)


if __name__ == "__main__":
    main()
