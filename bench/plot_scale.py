"""Chart of bench/scale.sh: bricking and rendering cost against the width of a sparse level set,
log-log, with width^2 (the surface, what is occupied) and width^3 (the box) drawn through the
first point of each series for comparison.

usage: plot_scale.py scale.csv scale.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from bench_csv import read_bench_csv, without_paths


def main(csv_path, png_path):
    comments, rows = read_bench_csv(csv_path)
    w = [float(r["width"]) for r in rows]
    fig, (mem, sec) = plt.subplots(1, 2, figsize=(11, 4.4))
    series_mem = [("brick_rss_mib", "brick: peak RSS"), ("final_rss_mib", "render to final: peak RSS")]
    series_sec = [("brick_s", "brick"), ("first_s", "render: first frame"), ("final_s", "render: final frame")]
    for ax, series, unit in ((mem, series_mem, "MiB"), (sec, series_sec, "s")):
        for key, label in series:
            y = [float(r[key]) for r in rows]
            ax.plot(w, y, "o-", label=label)
        y0 = float(rows[0][series[0][0]])
        for power, style in ((2, ":"), (3, "--")):
            ax.plot(w, [y0 * (x / w[0]) ** power for x in w], "k" + style, lw=0.8,
                    label=f"width^{power} (from the first point)")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("width of the level set (voxels)")
        ax.set_ylabel(unit)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    mem.set_title("memory")
    sec.set_title("time (process start to exit)")
    fig.suptitle(without_paths(comments[0] if comments else "bench/scale.sh"), fontsize=9)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
