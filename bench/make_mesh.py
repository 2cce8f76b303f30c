"""A large closed mesh for level-set benchmarks of the issue's size class (issues 12, 13).

  make_mesh.py OUT.obj [--spheres N] [--area A] [--seed S]

Writes an OBJ of N closed, non-overlapping triangulated spheres (icospheres) of varied radii
scattered in a box of aspect 8192:5223:3076 (the issue reporter's mesh), plus one torus tilted
off the axes so that images of it are not symmetric. Sizes are in units of the box's longest
edge, so `vdb_tool -read OUT.obj -mesh2ls d=W w=3` scales the mesh to width W. The radii are
scaled so that the total surface area is A: a narrow band of 3 voxels on each side holds
about 6 x area x W^2 active voxels (A = 0.55 gives about 230 M at W = 8192).
Deterministic: the same arguments give the same file.
"""
import argparse
import math

import numpy as np

BOX = np.array([8192.0, 5223.0, 3076.0]) / 8192.0


def icosphere(subdivisions):
    """Unit icosphere: vertices (n x 3) and triangles (m x 3), outward winding."""
    t = (1.0 + math.sqrt(5.0)) / 2.0
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0),
             (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
             (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11),
             (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
             (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
             (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [np.array(v, dtype=np.float64) / np.linalg.norm(v) for v in verts]
    for _ in range(subdivisions):
        midpoint = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                m = verts[a] + verts[b]
                verts.append(m / np.linalg.norm(m))
                midpoint[key] = len(verts) - 1
            return midpoint[key]

        refined = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            refined += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = refined
    return np.array(verts), np.array(faces)


def torus(major, minor, segments, rings):
    """Torus around the z axis: vertices and triangles, outward winding."""
    u = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    v = np.linspace(0.0, 2.0 * math.pi, rings, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    r = major + minor * np.cos(vv)
    verts = np.stack([r * np.cos(uu), r * np.sin(uu), minor * np.sin(vv)], axis=-1).reshape(-1, 3)
    faces = []
    for i in range(segments):
        for j in range(rings):
            a = i * rings + j
            b = ((i + 1) % segments) * rings + j
            c = ((i + 1) % segments) * rings + (j + 1) % rings
            d = i * rings + (j + 1) % rings
            faces += [(a, b, c), (a, c, d)]
    return verts, np.array(faces)


def rotation(axis, angle):
    axis = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def place_spheres(rng, count, torus_bound):
    """Non-overlapping (center, relative radius) pairs inside BOX, clear of the torus."""
    placed = []
    base = rng.uniform(0.3, 1.0, size=count) ** 1.5  # many small, a few large
    base = np.sort(base)[::-1]  # large ones first: they find room while there is some
    scale = 0.05 / base[0]
    for rel in base:
        radius = rel * scale
        for _ in range(2000):
            center = rng.uniform(radius, BOX - radius)
            if np.linalg.norm(center - torus_bound[0]) < radius + torus_bound[1]:
                continue
            if all(np.linalg.norm(center - c) > radius + r + 0.004 for c, r in placed):
                placed.append((center, radius))
                break
    return placed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--spheres", type=int, default=160)
    parser.add_argument("--area", type=float, default=0.55)
    parser.add_argument("--seed", type=int, default=13)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)

    torus_major, torus_minor = 0.11, 0.025
    torus_center = np.array([0.62, 0.30, 0.19])
    spheres = place_spheres(rng, args.spheres, (torus_center, torus_major + torus_minor + 0.01))
    torus_area = 4 * math.pi**2 * torus_major * torus_minor
    sphere_area = sum(4 * math.pi * r * r for _, r in spheres)
    # Shrink every sphere about its center to meet the area: they only get further apart.
    shrink = math.sqrt(max(args.area - torus_area, 1e-6) / sphere_area)
    shrink = min(shrink, 1.0)

    parts = []
    tv, tf = torus(torus_major, torus_minor, 256, 64)
    parts.append((tv @ rotation((1, 0.4, 0.2), 0.9).T + torus_center, tf))
    fine, coarse = icosphere(4), icosphere(3)
    for center, radius in spheres:
        r = radius * shrink
        verts, faces = fine if r > 0.03 else coarse
        parts.append((verts * r + center, faces))

    area = torus_area + sphere_area * shrink * shrink
    with open(args.out, "w") as obj:
        obj.write(f"# bench/make_mesh.py seed={args.seed} spheres={len(spheres)} "
                  f"area={area:.4f} (box edge 1)\n")
        offset = 1
        for verts, faces in parts:
            obj.write("".join(f"v {x:.7f} {y:.7f} {z:.7f}\n" for x, y, z in verts))
            obj.write("".join(f"f {a + offset} {b + offset} {c + offset}\n" for a, b, c in faces))
            offset += len(verts)
    lo = np.min([v.min(axis=0) for v, _ in parts], axis=0)
    hi = np.max([v.max(axis=0) for v, _ in parts], axis=0)
    print(f"{args.out}: {len(spheres)} spheres + 1 torus, {offset - 1} vertices, "
          f"area {area:.4f}, bbox {np.round(hi - lo, 4).tolist()}")


if __name__ == "__main__":
    main()
