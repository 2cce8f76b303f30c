#!/usr/bin/python3
"""The peer: VTK's vtkGPUVolumeRayCastMapper drawing the frame brickray bench accuracy --export described.

  xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 bench/peer_vtk.py DIR --step 0.5 [--frames 7]

Reads DIR/peer.json and DIR/volume.raw (written by brickray bench accuracy --export) and renders the same
volume, transfer function, camera and image size with VTK, shading off, linear interpolation,
sample distance = step x smallest spacing (AutoAdjustSampleDistances off, no jittering),
opacity per smallest spacing (ScalarOpacityUnitDistance), so that VTK corrects opacity for the
step as brickray does. Writes DIR/vtk_sSTEP.png (over black) and prints one JSON line with the
median frame time of --frames renders after two warm-up renders (each ended by glFinish).

Conventions that differ and how they are matched:
- brickray voxel (i,j,k) has its centre at origin + (i+1/2) * spacing; VTK puts point i at
  origin + i * spacing, so the VTK origin is shifted by half a voxel. VTK's box then ends at
  the outer voxel centres (brickray's half a voxel further out, clamp-to-edge): a thin rim.
- VTK terminates rays at opacity 1 - 1/255 (hard-coded in its shader); compare against
  brickray with --ert 0.996.
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support


def build_volume(meta, directory):
    dtype = np.uint8 if meta["type"] == "u8" else np.float32
    voxels = np.fromfile(os.path.join(directory, meta["raw"]), dtype=dtype)
    dims = meta["dims"]
    assert voxels.size == dims[0] * dims[1] * dims[2], "volume.raw does not match dims"
    image = vtk.vtkImageData()
    image.SetDimensions(*dims)
    image.SetSpacing(*meta["spacing"])
    image.SetOrigin(*[o + 0.5 * s for o, s in zip(meta["origin"], meta["spacing"])])
    array = numpy_support.numpy_to_vtk(voxels, deep=True)  # x fastest, as brickray stores it
    array.SetName("values")
    image.GetPointData().SetScalars(array)
    return image


def build_property(meta):
    lo, hi = meta["tf_range"]
    colors = vtk.vtkColorTransferFunction()
    colors.SetColorSpaceToRGB()
    for x, r, g, b in meta["tf_colors"]:
        colors.AddRGBPoint(lo + x * (hi - lo), r, g, b)
    opacity = vtk.vtkPiecewiseFunction()
    for x, a in meta["tf_opacities"]:
        opacity.AddPoint(lo + x * (hi - lo), a)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colors)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(meta["min_spacing"])  # opacity per voxel, as brickray's
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    return prop


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("dir")
    parser.add_argument("--step", type=float, default=0.5, help="voxels")
    parser.add_argument("--frames", type=int, default=7)
    args = parser.parse_args()
    with open(os.path.join(args.dir, "peer.json")) as f:
        meta = json.load(f)

    mapper = vtk.vtkGPUVolumeRayCastMapper()
    mapper.SetInputData(build_volume(meta, args.dir))
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetSampleDistance(args.step * meta["min_spacing"])
    mapper.SetImageSampleDistance(1.0)
    mapper.SetUseJittering(0)
    mapper.SetBlendModeToComposite()
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(build_property(meta))

    renderer = vtk.vtkRenderer()
    renderer.SetBackground(0, 0, 0)
    renderer.AddVolume(volume)
    camera = renderer.GetActiveCamera()
    camera.SetPosition(*meta["eye"])
    camera.SetFocalPoint(*meta["center"])
    camera.SetViewUp(*meta["up"])
    camera.SetViewAngle(meta["fov"])  # vertical, as brickray's
    renderer.ResetCameraClippingRange()
    window = vtk.vtkRenderWindow()
    window.SetMultiSamples(0)
    window.SetSize(*meta["size"])
    window.AddRenderer(renderer)

    def frame_ms():
        start = time.perf_counter()
        window.Render()
        window.WaitForCompletion()  # glFinish
        return (time.perf_counter() - start) * 1000.0

    warmup = [frame_ms() for _ in range(2)]  # shader compile, texture upload
    times = [frame_ms() for _ in range(args.frames)]

    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.SetInputBufferTypeToRGB()
    grab.ReadFrontBufferOff()
    grab.Update()
    out = os.path.join(args.dir, "vtk_s%g.png" % args.step)
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(out)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()
    info = window.ReportCapabilities()
    def capability(key):
        return next((l for l in info.splitlines() if key in l), "").split(":", 1)[-1].strip()
    print(json.dumps({"peer": "vtk", "vtk": vtk.vtkVersion.GetVTKVersion(), "gl_renderer": capability("OpenGL renderer"),
                      "gl_version": capability("OpenGL version"),
                      "name": meta["name"], "step": args.step, "median_ms": statistics.median(times),
                      "times_ms": [round(t, 2) for t in times], "warmup_ms": [round(t, 2) for t in warmup],
                      "image": out}))


if __name__ == "__main__":
    sys.exit(main())
