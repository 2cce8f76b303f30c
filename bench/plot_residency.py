#!/usr/bin/python3
"""Charts `brickray bench residency`'s CSV: time to the first final frame, bytes read against the view's
working set, and peak accounted GPU memory against the budget, each against the budget.
usage: bench/plot_residency.py RESULTS.csv OUT.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

from bench_csv import read_bench_csv  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    _, rows = read_bench_csv(sys.argv[1])
    budget = [float(r["budget_mib"]) for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    ax = axes[0]
    ax.plot(budget, [float(r["seconds"]) for r in rows], "o-")
    for r, b in zip(rows, budget):
        label = f'{r["frames"]} frames' + ("" if r["final"] == "1" else f', shift {r["level_shift"]}')
        ax.annotate(label, (b, float(r["seconds"])), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set(xscale="log", xlabel="GPU budget (MiB)", ylabel="seconds to a final (or converged) frame",
           title="Cold start to a final frame")
    ax = axes[1]
    ax.plot(budget, [float(r["read_ratio"]) for r in rows], "o-")
    ax.axhline(1.5, color="r", linestyle="--", label="target 1.5")
    ax.set(xscale="log", ylim=(0, max(2.0, max(float(r["read_ratio"]) for r in rows) * 1.1)),
           xlabel="GPU budget (MiB)", ylabel="bytes read / working set", title="Reads against the view's working set")
    ax.legend()
    ax = axes[2]
    ax.plot(budget, [float(r["peak_over_budget"]) for r in rows], "o-")
    ax.axhline(1.0, color="r", linestyle="--", label="budget")
    ax.set(xscale="log", ylim=(0, 1.1), xlabel="GPU budget (MiB)", ylabel="peak accounted / budget",
           title="Peak accounted GPU memory")
    ax.legend()
    for ax in axes:
        ax.set_xticks(budget)
        ax.get_xaxis().set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.minorticks_off()
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=100)


if __name__ == "__main__":
    main()
