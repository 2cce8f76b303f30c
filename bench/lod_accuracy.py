"""bench/lod_accuracy.sh's arithmetic and chart.

  lod_accuracy.py row NAME MODE DIR SIZE REF BIAS...
                                              CSV rows: each DIR/lod_BIAS.png against the
                                              supersampled (ref_ss.png) and 1-ray (ref_1.png)
                                              level-0 references, PSNR over 8-bit RGB, and for
                                              iso the silhouette IoU (pixels not black); SIZE
                                              and REF (how the reference was made) are copied
  lod_accuracy.py chart CSV PNG               PSNR (against the supersampled reference) against
                                              LOD bias and against frame time, per dataset/mode
"""
import json
import math
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, __import__("os").path.dirname(__file__))
from bench_csv import read_bench_csv, save_chart  # noqa: E402


def rgb(path):
    return np.asarray(mpimg.imread(path), dtype=np.float64)[..., :3]


def psnr(a, b):
    mse = float(np.mean((a - b) ** 2))
    return math.inf if mse == 0 else 10.0 * math.log10(1.0 / mse)


def iou(a, b):
    ma, mb = a.max(axis=2) > 0, b.max(axis=2) > 0
    union = np.logical_or(ma, mb).sum()
    return float(np.logical_and(ma, mb).sum()) / float(union) if union else 1.0


def row(name, mode, folder, size, reference, biases):
    ss, one = rgb(f"{folder}/ref_ss.png"), rgb(f"{folder}/ref_1.png")
    ref_ms = json.load(open(f"{folder}/ref_1.json"))["frame_ms"]
    for bias in biases:
        img = rgb(f"{folder}/lod_{bias}.png")
        s = json.load(open(f"{folder}/lod_{bias}.json"))
        silhouette = f"{iou(img, ss):.4f}" if mode == "iso" else ""
        print(f"{name},{mode},{bias},{psnr(img, ss):.2f},{psnr(img, one):.2f},{silhouette},"
              f"{s['frame_ms']:.1f},{s['bytes_read']},{s['bricks_resident']},{s['level_shift']},"
              f"{str(s['final']).lower()},{ref_ms:.1f},{size},{reference}")


def chart(csv_path, png):
    comments, rows = read_bench_csv(csv_path)
    series = {}
    for r in rows:
        series.setdefault((r["dataset"], r["mode"]), []).append(r)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5))
    for (dataset, mode), rs in sorted(series.items()):
        rs.sort(key=lambda r: float(r["lod_bias"]))
        bias = [float(r["lod_bias"]) for r in rs]
        db = [min(float(r["psnr_ss4"]), 80.0) for r in rs]
        ms = [float(r["frame_ms"]) for r in rs]
        style = "-o" if mode == "dvr" else "--s"
        label = f"{dataset} {mode}" + (f" ({rs[0]['reference']} ref)" if rs[0].get("reference") else "")
        left.plot(bias, db, style, label=label)
        right.plot(ms, db, style, label=label)
        for b, x, y in zip(bias, ms, db):
            right.annotate(f"{b:+g}", (x, y), fontsize=6, xytext=(2, 2), textcoords="offset points")
    left.set_xlabel("LOD bias (levels; 0: a voxel per pixel footprint)")
    left.set_ylabel("PSNR against level 0, supersampled (dB)")
    left.axhline(35, color="#999999", lw=0.8, ls=":")
    left.axhline(30, color="#bbbbbb", lw=0.8, ls=":")
    right.set_xscale("log")
    right.set_xlabel("frame time of the final frame (ms, log)")
    right.set_ylabel("PSNR (dB)")
    left.legend(fontsize=7)
    left.grid(alpha=0.3)
    right.grid(alpha=0.3)
    save_chart(fig, png, comments, 110)


if __name__ == "__main__":
    if sys.argv[1] == "row":
        row(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6], sys.argv[7:])
    elif sys.argv[1] == "chart":
        chart(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
