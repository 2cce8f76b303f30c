#!/usr/bin/python3
"""Charts brickray bench accuracy's CSV: GPU frame time (x, log) against PSNR to the CPU reference (y),
one point per method x step x early-termination threshold, with the Pareto front (no other
point is both faster and more accurate) drawn and labelled.
Several CSVs (one dataset at several settings, e.g. levels of detail) share one chart and one
front; each point's dataset is then told by its marker's edge (black for the first CSV, none for
the second, grey for a third) and named on the front.
usage: bench/plot_speed_accuracy.py ACCURACY.csv [MORE.csv ...] OUT.png"""
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.lines  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

from bench_csv import METHOD_COLORS, read_bench_csv, without_paths  # noqa: E402

STEP_MARKERS = {0.25: "o", 0.5: "s", 1.0: "^", 2.0: "D"}
ERT_FILL = {1.0: "full", 0.99: "left", 0.95: "none"}


def pareto(points):
    """Indices of the points no other point beats in both time (lower) and PSNR (higher)."""
    front, best = [], float("-inf")
    for i in sorted(range(len(points)), key=lambda i: (points[i][0], -points[i][1])):
        if points[i][1] > best:
            front.append(i)
            best = points[i][1]
    return front


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    header, rows = [], []
    for path in sys.argv[1:-1]:
        comments, more = read_bench_csv(path)
        header += comments
        rows += more
    datasets = list(dict.fromkeys(r["dataset"] for r in rows))
    edges = ["k", "none", "#888888"]
    pts = [(float(r["median_ms"]), float(r["psnr_db"])) for r in rows]
    fig, ax = plt.subplots(figsize=(12, 6.5))
    for r, (x, y) in zip(rows, pts):
        step, ert = float(r["step"]), float(r["ert"])
        edge = edges[datasets.index(r["dataset"]) % len(edges)] if len(datasets) > 1 else None
        ax.plot(x, y, linestyle="none", marker=STEP_MARKERS.get(step, "x"), markersize=8,
                color=METHOD_COLORS.get(r["method"], "k"), fillstyle=ERT_FILL.get(ert, "full"),
                markerfacecoloralt="white", alpha=0.9, **({"markeredgecolor": edge} if edge else {}))
    front = pareto(pts)
    fx, fy = [pts[i][0] for i in front], [pts[i][1] for i in front]
    ax.plot(fx, fy, "k--", drawstyle="steps-post", linewidth=1, zorder=0)
    ax.plot(fx, fy, "o", markersize=15, markerfacecolor="none", markeredgecolor="k", linewidth=1)
    for i in front:
        r = rows[i]
        name = f'{r["dataset"]}: ' if len(datasets) > 1 else ""
        jitter = " jitter" if r.get("jitter") == "1" else ""
        adaptive = f' adaptive {float(r["adaptive"]):g}' if float(r.get("adaptive") or 0) > 0 else ""
        ax.annotate(f'{name}{r["method"]} s{float(r["step"]):g} e{float(r["ert"]):g}{jitter}{adaptive}', pts[i],
                    textcoords="offset points",
                    xytext=(8, -3), fontsize=7)
    handles = [matplotlib.lines.Line2D([], [], color=c, marker="o", linestyle="none", label=m)
               for m, c in METHOD_COLORS.items()]
    handles += [matplotlib.lines.Line2D([], [], color="k", marker=mk, linestyle="none", label=f"step {s:g} voxel")
                for s, mk in STEP_MARKERS.items()]
    handles += [matplotlib.lines.Line2D([], [], color="k", marker="o", fillstyle=fs, markerfacecoloralt="white",
                                        linestyle="none", label="no early termination" if e == 1 else f"ert {e:g}")
                for e, fs in ERT_FILL.items()]
    handles.append(matplotlib.lines.Line2D([], [], color="k", linestyle="--", marker="o", markerfacecolor="none",
                                           markersize=10, label="Pareto front"))
    if len(datasets) > 1:
        handles += [matplotlib.lines.Line2D([], [], color="#bbbbbb", marker="s", linestyle="none", markersize=8,
                                            markeredgecolor=edges[k % len(edges)], label=d)
                    for k, d in enumerate(datasets)]
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set(xscale="log", xlabel="GPU frame time, median (ms, log scale)",
           ylabel="PSNR to the CPU reference at step 0.125 (dB, RGBA premultiplied)",
           title=f'Speed against accuracy: {", ".join(datasets)}')
    ax.grid(True, which="both", alpha=0.3)
    for k, line in enumerate(header[:3]):
        fig.text(0.01, 0.005 + 0.018 * (len(header[:3]) - 1 - k), textwrap.shorten(without_paths(line), 230), fontsize=6.5,
                 color="#555555")
    fig.tight_layout(rect=(0, 0.02 + 0.018 * len(header[:3]), 1, 1))
    fig.savefig(sys.argv[-1], dpi=110)
    print(f"# front: {', '.join(rows[i]['method'] + ' s' + rows[i]['step'] + ' e' + rows[i]['ert'] for i in front)}",
          file=sys.stderr)


if __name__ == "__main__":
    main()
