#!/usr/bin/python3
"""Charts bench_bricking.sh's CSV: throughput (MB/s of input) of reading the file (cat), copying
it to the same disk (dd oflag=direct) and bricking it with each codec, per voxel type, each bar
labelled with its throughput as a fraction of the read's; the target (half the read bandwidth
with codec none) drawn per type.
usage: bench/plot_bricking.py BRICKING.csv OUT.png"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

RUNS = ["cat", "copy", "none", "lz4", "zstd"]
LABELS = {"cat": "read (cat)", "copy": "copy (dd direct)", "none": "brick, codec none",
          "lz4": "brick, codec lz4", "zstd": "brick, codec zstd"}
COLORS = {"cat": "#444444", "copy": "#999999", "none": "#d62728", "lz4": "#1f77b4", "zstd": "#2ca02c"}


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{sys.argv[1]}: no rows")
    types = list(dict.fromkeys(r["type"] for r in rows))
    by = {(r["type"], r["run"]): r for r in rows}
    fig, ax = plt.subplots(figsize=(10, 5.5))
    width = 0.8 / len(RUNS)
    for k, run in enumerate(RUNS):
        xs, ys = [], []
        for i, t in enumerate(types):
            if (t, run) in by:
                xs.append(i + (k - (len(RUNS) - 1) / 2) * width)
                ys.append(float(by[(t, run)]["mb_per_s"]))
        ax.bar(xs, ys, width, color=COLORS[run], label=LABELS[run])
        for x, y, t in zip(xs, ys, [t for t in types if (t, run) in by]):
            fraction = y / float(by[(t, "cat")]["mb_per_s"])
            ax.annotate(f"{y:.0f}\n{fraction:.2f}x", (x, y), ha="center", va="bottom", fontsize=8)
    for i, t in enumerate(types):
        half = 0.5 * float(by[(t, "cat")]["mb_per_s"])
        ax.plot([i - 0.45, i + 0.45], [half, half], "k:", linewidth=1)
    ax.plot([], [], "k:", linewidth=1, label="target: half the read bandwidth")
    ax.set_xticks(range(len(types)))
    ax.set_xticklabels([f"{t} {by[(t, 'cat')]['dims']} ({int(by[(t, 'cat')]['bytes']) / 2**30:.1f} GiB)"
                        for t in types])
    ax.set_ylabel("MB/s of input (cold page cache)")
    ax.set_title("Bricking throughput against reading and copying the same file\n"
                 "(bar labels: MB/s, and the fraction of the read's throughput)")
    ax.legend(fontsize=9, loc="upper right")
    ax.set_ylim(0, max(float(r["mb_per_s"]) for r in rows) * 1.2)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=90)


if __name__ == "__main__":
    main()
