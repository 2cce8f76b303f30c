#!/usr/bin/python3
"""OpenVDB's vdb_render (CPU ray marcher, libopenvdb-tools) on the fog VDB that brickray bench accuracy
--export described, from the same camera at the same image size and primary step (voxels).
Runs it --runs times and appends one JSON line to DIR/vdb_render.jsonl: the "ray-tracing ... completed in X sec"
figure vdb_render -v prints (file reading excluded) and the wall time of each run, and the
image DIR/vdb_render.png. vdb_render lights the fog (single scattering, shadow rays every
-shadowstep 3 voxels): a different, costlier integrator than brickray's emission-absorption, so
only the frame times are compared, not the images.
usage: bench/peer_vdb_render.py DIR --step 0.5 --runs 1"""
import argparse
import json
import os
import re
import statistics
import subprocess
import time


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("dir")
    parser.add_argument("--step", type=float, default=0.5)
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    with open(os.path.join(args.dir, "peer.json")) as f:
        meta = json.load(f)
    vec = lambda v: ",".join("%.9g" % c for c in v)  # noqa: E731
    command = ["nice", "-n", "10", "vdb_render", os.path.join(args.dir, "fog.vdb"),
               os.path.join(args.dir, "vdb_render.png"), "-res", "%dx%d" % tuple(meta["size"]),
               "-translate", vec(meta["eye"]), "-lookat", vec(meta["center"]), "-up", vec(meta["up"]),
               "-fov", "%g" % meta["fov"], "-step", "%g" % args.step, "-cpus", "0", "-v"]
    render_s, wall_s = [], []
    for _ in range(args.runs):
        start = time.perf_counter()
        log = subprocess.run(command, check=True, capture_output=True, text=True)
        wall_s.append(time.perf_counter() - start)
        text = log.stdout + log.stderr
        match = re.search(r"ray-tracing.*?\n.*?completed in ([0-9.]+) sec", text)
        if not match:
            raise SystemExit("vdb_render printed no ray-tracing time:\n" + text)
        render_s.append(float(match.group(1)))
    result = {"peer": "vdb_render", "command": " ".join(command[3:]), "render_ms": [1000 * s for s in render_s],
              "median_render_ms": 1000 * statistics.median(render_s), "wall_ms": [round(1000 * s, 1) for s in wall_s]}
    with open(os.path.join(args.dir, "vdb_render.jsonl"), "a") as f:
        f.write(json.dumps(result) + "\n")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
