#!/usr/bin/python3
"""Charts `brickray bench tf-edit`'s CSV: the time from a transfer-function edit to updated skip
maps (median, bars from fastest to slowest edit; log scale) against the volume's brick count
(log scale), one line per method.
usage: bench/plot_tf_edit.py TF_EDIT.csv OUT.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from bench_csv import METHOD_COLORS, METHOD_MARKERS, read_bench_csv, save_chart  # noqa: E402

METHOD_LABELS = {"chebyshev": "min/max occupancy + isotropic map (chebyshev)",
                 "chebyshev-aniso": "min/max occupancy + 8 octant maps (chebyshev-aniso)",
                 "voxel-classified": "voxel-classified occupancy + isotropic map"}


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    header, rows = read_bench_csv(sys.argv[1])
    fig, ax = plt.subplots(figsize=(8, 5))
    for m in dict.fromkeys(r["method"] for r in rows):
        pts = sorted((int(r["bricks"]), float(r["median_ms"]), float(r["min_ms"]), float(r["max_ms"]))
                     for r in rows if r["method"] == m)
        x, y = [p[0] for p in pts], [p[1] for p in pts]
        err = [[p[1] - p[2] for p in pts], [p[3] - p[1] for p in pts]]
        ax.errorbar(x, y, yerr=err, marker=METHOD_MARKERS.get(m, "o"), capsize=3, color=METHOD_COLORS.get(m, "k"),
                    label=METHOD_LABELS.get(m, m))
    ax.set(xscale="log", yscale="log", xlabel="bricks of 32³ in the volume (log scale), and its dims",
           ylabel="edit to updated skip maps, median (ms, log scale)",
           title="Transfer-function edit latency against brick count")
    # One tick per volume: its brick count and its dims.
    volumes = sorted({(int(r["bricks"]), r["dims"]) for r in rows})
    ax.set_xticks([v[0] for v in volumes], [f"{v[0]}\n{v[1]}" for v in volumes])
    ax.minorticks_off()
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    save_chart(fig, sys.argv[2], header, dpi=100)


if __name__ == "__main__":
    main()
