"""What the chart scripts of `brickray bench` share: reading a benchmark CSV (# comment lines,
then a header and rows) and one colour and marker per skipping method."""
import csv
import os
import re
import sys

METHOD_COLORS = {"none": "#444444", "bricks": "#1f77b4", "occupancy": "#2ca02c", "chebyshev": "#d62728",
                 "chebyshev-aniso": "#9467bd", "voxel-classified": "#ff7f0e"}
# Distinct markers: the lossless methods take the same samples, and their lines overlap.
METHOD_MARKERS = {"none": "o", "bricks": "s", "occupancy": "^", "chebyshev": "D", "chebyshev-aniso": "v",
                  "voxel-classified": "x"}


def read_bench_csv(path):
    """The comment lines (without '#') and the rows as dicts; exits naming the file if it has no rows."""
    with open(path) as f:
        lines = f.readlines()
    comments = [line[1:].strip() for line in lines if line.startswith("#")]
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    if not rows:
        sys.exit(f"{path}: no rows")
    return comments, rows


def without_paths(text):
    """`text` with every absolute path (a word that starts with '/') cut to its basename: a chart
    names the dataset, not the folder of the machine that measured it. A slash inside a word (a GL
    renderer such as "NVIDIA H100/PCIe/SSE2") is kept."""
    return re.sub(r"(?<!\S)/[^\s,()]+", lambda m: os.path.basename(m.group(0)), text)


def save_chart(fig, path, comments, dpi, top=1.0):
    """Writes `fig` as a PNG with the CSV's first comment line (GL renderer, volume, settings) as a
    footnote; the axes fill the figure up to `top` (a fraction of its height)."""
    if comments:
        fig.text(0.01, 0.005, without_paths(comments[0]), fontsize=7, color="#555555")
    fig.tight_layout(rect=(0, 0.03, 1, top))
    fig.savefig(path, dpi=dpi)
