#!/usr/bin/python3
"""Summarises bench/peer.sh's output folder: frame times (median over the alternating repeats of
each run's median) and PSNR of brickray's GPU image and VTK's image to brickray's CPU reference
(8-bit RGB composited over black, as the PNGs hold them); prints markdown tables and writes the
side-by-side figures OUT/peer_DATASET.png and OUT/peer_vdb.png.
usage: bench/compare_peer.py OUTDIR"""
import csv
import glob
import json
import math
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def rgb(path):
    image = plt.imread(path)[..., :3].astype(np.float64)  # PNG: floats in [0,1]
    return image * 255.0


def psnr(a, b):
    mse = float(np.mean((a - b) ** 2))
    return math.inf if mse == 0 else 10 * math.log10(255.0**2 / mse)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def our_times(directory):
    """{(method, step, ert): [median ms of each repeat]}"""
    times = {}
    for path in sorted(glob.glob(os.path.join(directory, "times_*.csv"))):
        for r in read_csv(path):
            times.setdefault((r["method"], r["step"], r["ert"]), []).append(float(r["median_ms"]))
    return times


def jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def side_by_side(panels, out, title):
    fig, axes = plt.subplots(1, len(panels), figsize=(3.2 * len(panels), 3.6))
    for ax, (label, image) in zip(axes, panels):
        ax.imshow(np.clip(image / 255.0, 0, 1))
        ax.set_title(label, fontsize=8)
        ax.axis("off")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def vtk_section(out, directory):
    name = os.path.basename(directory)[len("peer_"):]
    reference = rgb(os.path.join(directory, "reference.png"))
    runs = jsonl(os.path.join(directory, "vtk.jsonl"))
    step = runs[0]["step"]
    vtk_ms = [r["median_ms"] for r in runs]
    vtk_image = rgb(runs[0]["image"])
    vtk_med = statistics.median(vtk_ms)
    print(f"\n### {name}: step {step:g} voxel, {reference.shape[1]}x{reference.shape[0]}\n")
    print(f"- VTK {runs[0]['vtk']}, {runs[0]['gl_renderer']}, {runs[0]['gl_version']} (GLX, Xvfb)")
    print("\n| renderer | early termination | median ms (each repeat) | VTK time / this | "
          "PSNR to CPU reference (dB) | PSNR to VTK (dB) |")
    print("|---|---|---|---|---|---|")
    print(f"| VTK vtkGPUVolumeRayCastMapper | 0.996 (built in) | {vtk_med:.1f} ({', '.join('%.0f' % t for t in vtk_ms)})"
          f" | 1.00x | {psnr(vtk_image, reference):.2f} | - |")
    ours = our_times(directory)
    best = None
    for (method, s, ert), ms in sorted(ours.items(), key=lambda kv: (kv[0][2] != "0.996", kv[0][0])):
        image = rgb(os.path.join(directory, f"gpu_{method}_s{float(s):g}_e{float(ert):g}.png"))
        med = statistics.median(ms)
        print(f"| brickray GPU, {method} | {ert} | {med:.1f} ({', '.join('%.0f' % t for t in ms)}) | "
              f"{vtk_med / med:.2f}x | {psnr(image, reference):.2f} | {psnr(image, vtk_image):.2f} |")
        if method == "chebyshev-aniso" and ert == "0.996":
            best = image
    diff = np.abs(best - vtk_image) * 4.0
    side_by_side([("CPU reference, step 0.125", reference), ("brickray GPU, chebyshev-aniso, step 0.5", best),
                  ("VTK GPU, step 0.5", vtk_image), ("|brickray - VTK| x 4", diff)],
                 os.path.join(out, f"peer_{name}.png"), f"{name}: same volume, transfer function and camera")


def vdb_section(out, directory):
    runs = jsonl(os.path.join(directory, "vdb_render.jsonl"))
    vdb_ms = [r["median_render_ms"] for r in runs]
    vdb_med = statistics.median(vdb_ms)
    with open(os.path.join(directory, "peer.json")) as f:
        meta = json.load(f)
    dims = "x".join(str(d) for d in meta["dims"])
    print(f"\n### vdb_render: fog.vdb ({dims} voxels, vdb_tool -platonic f=12 s=100 v=0.5 -ls2fog), "
          f"{meta['size'][0]}x{meta['size'][1]}, step 0.5 voxel\n")
    print(f"- vdb_render: `{runs[0]['command']}`")
    print("\n| renderer | median ms (each repeat) | vdb_render time / this |\n|---|---|---|")
    print(f"| vdb_render (CPU, 2 threads, lit: shadow rays every 3 voxels) | {vdb_med:.1f} "
          f"({', '.join('%.0f' % t for t in vdb_ms)}) | 1.00x |")
    for (method, s, ert), ms in sorted(our_times(directory).items()):
        med = statistics.median(ms)
        print(f"| brickray GPU, {method}, ert {ert} | {med:.1f} ({', '.join('%.0f' % t for t in ms)}) | "
              f"{vdb_med / med:.2f}x |")
    panels = [("brickray GPU, tf default, chebyshev-aniso", rgb(os.path.join(directory, "gpu_chebyshev-aniso_s0.5_e0.996.png"))),
              ("vdb_render (lit fog)", rgb(os.path.join(directory, "vdb_render.png")))]
    side_by_side(panels, os.path.join(out, "peer_vdb.png"), "fog.vdb: same camera (different integrators)")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    for directory in sorted(glob.glob(os.path.join(out, "peer_*"))):
        if os.path.isdir(directory):
            vtk_section(out, directory)
    if os.path.exists(os.path.join(out, "vdb", "vdb_render.jsonl")):
        vdb_section(out, os.path.join(out, "vdb"))


if __name__ == "__main__":
    main()
