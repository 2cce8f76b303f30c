"""The default camera of one .brk file, as a --camera spec for rendering another.

  default_camera.py INFO.json    (INFO.json: `brickray info FILE.brk --json`)

Prints eye=...,center=...,up=0,0,1,fov=30: Camera::orbit(volume, 30, 20, 2.5), the view
`render` draws without --camera or --orbit (tools/render_inputs.cpp, parseCamera), in world
coordinates (origin + dims x spacing).
Two level sets of one mesh at two widths have different boxes (each is the mesh's bounding box
plus a band of 3 voxels of its own size, 0.6% of the width at 1024, 0.07% at 8192), so their
default cameras differ by that much; rendering the reference with the other's camera makes
the two images overlay exactly.
"""
import json
import math
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    info = json.load(open(sys.argv[1]))
    extent = [d * s for d, s in zip(info["dims"], info["spacing"])]
    center = [o + 0.5 * e for o, e in zip(info["origin"], extent)]
    az, el, distance = math.radians(30.0), math.radians(20.0), 2.5 * max(extent)
    direction = [math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)]
    eye = [c + d * distance for c, d in zip(center, direction)]

    def vec(v):
        return ",".join(f"{x:.17g}" for x in v)

    print(f"eye={vec(eye)},center={vec(center)},up=0,0,1,fov=30")


if __name__ == "__main__":
    main()
