"""Does an isosurface image show the reference's surface, in the same place? (issue 12)

  hit_mask_iou.py REF.png IMG.png [...]   one line per IMG: "iou coverage hits ref_hits"

Both images are rendered on a black background (render --background 0,0,0), so a pixel whose
ray hit the surface is any pixel that is not black (iso shading has an ambient term: a hit is
never exactly black). IoU is |hit(IMG) & hit(REF)| / |hit(IMG) | hit(REF)|; coverage is the
part of the reference's hit pixels that IMG hits too, |hit(IMG) & hit(REF)| / |hit(REF)|.
"""
import sys

import numpy as np
from PIL import Image


def hit_mask(path):
    rgb = np.asarray(Image.open(path).convert("RGB"), dtype=np.uint8)
    return rgb.max(axis=2) > 0


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    ref = hit_mask(sys.argv[1])
    for path in sys.argv[2:]:
        img = hit_mask(path)
        if img.shape != ref.shape:
            sys.exit(f"{path}: {img.shape[1]}x{img.shape[0]}, the reference is "
                     f"{ref.shape[1]}x{ref.shape[0]}")
        both = int(np.count_nonzero(img & ref))
        either = int(np.count_nonzero(img | ref))
        iou = both / either if either else 1.0
        coverage = both / int(np.count_nonzero(ref)) if ref.any() else 1.0
        print(f"{iou:.4f} {coverage:.4f} {int(np.count_nonzero(img))} {int(np.count_nonzero(ref))}")


if __name__ == "__main__":
    main()
