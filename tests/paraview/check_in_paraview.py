"""relrad's files in ParaView itself, as the README tells users to open them (run by pvbatch).

Usage: pvbatch check_in_paraview.py RELRAD SCENE.json WORK_DIR

Solves SCENE.json with RELRAD, renders views with it, then opens in ParaView the solution (and
checks it opens coloured by reflected_luminance, which the lamps do not dominate), a fields
file, an apparent mesh and a fly-through's fields.pvd; colours each by `display_srgb`
with Map Scalars off and ambient-only lighting (the README's recipe), puts ParaView's camera
where relrad's was, saves screenshots and compares them with relrad's PNG of the same view.

A comparison passes when the mean absolute difference per channel (0-255) is below MEAN_TOL and
below a quarter of the PNG's own spread (its mean absolute deviation from its mean colour): a
blank, mis-framed or randomly coloured screenshot is far from the PNG on both counts. Prints one
line per check and exits 1 if any fails.
"""
import json
import os
import subprocess
import sys

import numpy
from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader

SIZE = (160, 160)
# The official Cornell camera (examples/cornell_box/run.sh).
POSE = ["--position", "0.278,0.273,-0.8", "--forward", "0,0,1", "--up", "0,1,0", "--fov", "39.3"]
# Where the screenshots may differ from relrad's PNG of the same view (measured, see the README):
# relrad's PNGs shade each pixel from the solution's vertex reconstruction, the .vtp colours are
# one per cell (patch or apparent-mesh triangle), and silhouettes are sampled at 1 ray per pixel
# against ParaView's rasterisation. MEAN_TOL is about twice the largest mean difference measured.
MEAN_TOL = 6.0

failures = []


def check(name, ok, detail):
    print(("PASS " if ok else "FAIL ") + name + ": " + detail, flush=True)
    if not ok:
        failures.append(name)


def run(*args):
    result = subprocess.run(list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        sys.exit("failed: " + " ".join(args) + "\n" + result.stdout)


def read_png(path):
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3]
    return numpy.flipud(pixels).astype(float)  # VTK's rows run bottom-up


def field(source, name):
    """A number array of the dataset's field data, as a list."""
    data = simple.servermanager.Fetch(source)
    array = data.GetFieldData().GetArray(name)
    return [array.GetValue(i) for i in range(array.GetNumberOfTuples() * array.GetNumberOfComponents())]


def screenshot(source, png, position, focal_point, view_up, view_angle):
    """Show source coloured by display_srgb as the README says; save and read back a screenshot."""
    view = simple.CreateRenderView()
    view.ViewSize = list(SIZE)
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [0.0, 0.0, 0.0]
    display = simple.Show(source, view)
    simple.ColorBy(display, ("CELLS", "display_srgb"))
    display.MapScalars = 0
    display.Ambient = 1.0
    display.Diffuse = 0.0
    display.Specular = 0.0
    view.CameraPosition = position
    view.CameraFocalPoint = focal_point
    view.CameraViewUp = view_up
    view.CameraViewAngle = view_angle
    view.CameraParallelProjection = 0
    simple.Render(view)
    simple.SaveScreenshot(png, view, ImageResolution=list(SIZE))
    simple.Delete(view)
    return read_png(png)


def compare(name, shot, reference):
    if shot.shape != reference.shape:
        check(name, False, "screenshot %s, PNG %s" % (shot.shape, reference.shape))
        return
    mean = numpy.abs(shot - reference).mean()
    spread = numpy.abs(reference - reference.reshape(-1, 3).mean(axis=0)).mean()
    check(name, mean < MEAN_TOL and mean < 0.25 * spread,
          "mean |screenshot - PNG| = %.2f of 255 (tolerance %.1f; the PNG's own spread %.1f)"
          % (mean, MEAN_TOL, spread))


def scene_camera(source):
    """ParaView camera arguments for a scene-frame file seen from its observer (its field data:
    the README's recipe)."""
    eye = field(source, "observer_position_m")
    forward = field(source, "camera_forward")
    return dict(position=eye, focal_point=[eye[i] + forward[i] for i in range(3)],
                view_up=field(source, "camera_up"),
                view_angle=field(source, "camera_vertical_fov_deg")[0])


def main():
    relrad, scene, work = sys.argv[1:4]
    simple._DisableFirstRenderCameraReset()  # the camera is set by hand, as the README says
    os.makedirs(work, exist_ok=True)
    out = lambda name: os.path.join(work, name)
    size = ["--size", "%dx%d" % SIZE, "-q"]
    run(relrad, "solve", scene, "-o", out("solution.vtp"), "-q")

    # 1. The solution at its display_exposure: the rest view rendered at that exposure.
    solution = simple.XMLPolyDataReader(FileName=[out("solution.vtp")])
    exposure = field(solution, "display_exposure")[0]
    run(relrad, "view", out("solution.vtp"), *POSE, *size, "--exposure", repr(exposure),
        "-o", out("solution_view.png"))
    compare("solution display_srgb vs relrad view --exposure display_exposure",
            screenshot(solution, out("pv_solution.png"), position=[0.278, 0.273, -0.8],
                       focal_point=[0.278, 0.273, 0.2], view_up=[0, 1, 0], view_angle=39.3),
            read_png(out("solution_view.png")))

    # The colouring ParaView picks on opening: reflected_luminance, whose range the lamp does
    # not stretch to its own 10,000 cd m^-2 (the walls then span the colour map).
    view = simple.CreateRenderView()
    default = simple.Show(solution, view)
    data = simple.servermanager.Fetch(solution).GetCellData()
    reflected_max = data.GetArray("reflected_luminance").GetRange()[1]
    luminance_max = data.GetArray("luminance").GetRange()[1]
    check("solution opens coloured by reflected_luminance",
          list(default.ColorArrayName) == ["CELLS", "reflected_luminance"]
          and reflected_max < 0.2 * luminance_max,
          "coloured by %s; reflected_luminance up to %.0f cd m^-2, luminance up to %.0f"
          % (list(default.ColorArrayName), reflected_max, luminance_max))
    simple.Delete(view)

    # 2. A fields file of the rest view (default exposure: the rest view's key).
    run(relrad, "view", out("solution.vtp"), *POSE, *size, "-o", out("rest.png"),
        "--fields", out("rest_fields.vtp"))
    fields = simple.XMLPolyDataReader(FileName=[out("rest_fields.vtp")])
    compare("fields display_srgb vs the rest view's PNG",
            screenshot(fields, out("pv_fields.png"), **scene_camera(fields)),
            read_png(out("rest.png")))

    # 3. The apparent mesh at 0.5c, in camera axes: a camera at the origin looking down -z. At
    # its own exposure (at the rest view's the searchlight makes it nearly white).
    run(relrad, "view", out("solution.vtp"), *POSE, *size, "--beta", "0,0,0.5",
        "--auto-exposure", "self", "-o", out("moving.png"), "--apparent-mesh", out("apparent.vtp"))
    apparent = simple.XMLPolyDataReader(FileName=[out("apparent.vtp")])
    fov = field(apparent, "camera_vertical_fov_deg")[0]
    compare("apparent mesh display_srgb vs the 0.5c view's PNG",
            screenshot(apparent, out("pv_apparent.png"), position=[0, 0, 0],
                       focal_point=[0, 0, -1], view_up=[0, 1, 0], view_angle=fov),
            read_png(out("moving.png")))

    # 4. A fly-through's fields.pvd: its time steps are the frames' proper times, and the frame
    # at rest (the first) looks like that frame's PNG.
    path = out("path.json")
    with open(path, "w") as f:
        json.dump({"format_version": 1,
                   "worldline": {"type": "hyperbolic", "start_m": [0.278, 0.273, -0.8],
                                 "direction": [0, 0, 1], "acceleration_m_s2": 1.163e17,
                                 "initial_beta": 0},
                   "camera": {"orientation": "velocity"},
                   "frames": {"count": 4, "duration_s": 3e-9, "step": "proper_time"}}, f)
    run(relrad, "fly", out("solution.vtp"), path, "-o", out("fly"), "--fields", *size)
    with open(out("fly/frames.json")) as f:
        frames = json.load(f)
    taus = [frame["tau_s"] for frame in (frames["frames"] if isinstance(frames, dict) else frames)]
    series = simple.PVDReader(FileName=out("fly/fields.pvd"))
    steps = list(series.TimestepValues)
    check("fields.pvd time steps", len(steps) == 4 and
          all(abs(a - b) <= 1e-9 * max(abs(b), 1e-30) for a, b in zip(steps, taus)),
          "%d steps %s, frames.json tau_s %s" % (len(steps), steps, taus))
    # Without the .pvd, each file's TimeValue gives ParaView the same time.
    last = simple.XMLPolyDataReader(FileName=[out("fly/fields_000003.vtp")])
    single = list(last.TimestepValues) if last.TimestepValues else []
    check("fields_000003.vtp TimeValue", len(single) == 1 and abs(single[0] - taus[3]) <= 1e-9 * taus[3],
          "TimestepValues %s, tau_s %s" % (single, taus[3]))
    simple.GetAnimationScene().UpdateAnimationUsingDataTimeSteps()
    simple.GetAnimationScene().AnimationTime = steps[0]
    series.UpdatePipeline(steps[0])
    compare("fields.pvd at its first time step vs frame_000000.png",
            screenshot(series, out("pv_fly0.png"), **scene_camera(series)),
            read_png(out("fly/frame_000000.png")))

    if failures:
        sys.exit("relrad ParaView checks failed: " + ", ".join(failures))
    print("relrad ParaView checks: all passed")


main()
