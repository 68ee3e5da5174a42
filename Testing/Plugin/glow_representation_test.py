"""pvbatch test: the "NeuroGlow Volume" representation renders the real Colin27 T1 with a
simulated motor activation glowing over the precentral gyri, takes its emission from a
ParaView lookup table, draws its first frame at once and its lighting (computed on a thread
of its own) when it is done, recomputes AL when the T1's opacity is edited (not its colours),
keeping the previous AL on screen meanwhile, and cuts the anatomy with its clip plane.
Usage: pvbatch glow_representation_test.py PLUGIN NEUROGLOW DATA_DIR SOURCE_DIR OUT_DIR
"""
import os
import sys
import tempfile
import time

import nibabel
import numpy
from paraview.simple import *  # noqa: F401,F403
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util.numpy_support import vtk_to_numpy

plugin, neuroglow, data, source, out = sys.argv[1:6]
sys.path.insert(0, os.path.join(source, "Testing", "Scripts"))
from neuroglow_fixtures import black_background, simulated_motor_activity  # noqa: E402
LoadPlugin(plugin, remote=False, ns=globals())
presets = os.path.join(source, "Resources", "Presets")
os.makedirs(out, exist_ok=True)
results = []


def check(what, ok, detail=""):
    results.append(ok)
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def lit(rep):
    """Waits for the representation's own lighting to finish what the last frame asked for."""
    rep.SMProxy.InvokeCommand("WaitForLighting")


def picture(view, name, rep=None):
    if rep is not None:  # a frame says what it draws with; the finished lighting is drawn next
        Render(view)
        lit(rep)
    path = os.path.join(out, name)
    SaveScreenshot(path, view, ImageResolution=[400, 400])
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3]
    return pixels.astype(float) / 255.0  # row 0 = bottom (VTK's order)


work = tempfile.mkdtemp(prefix="neuroglow-glow-rep-")
activation_path, _, matrix = simulated_motor_activity(neuroglow, data, work)

t1 = NeuroGlowReader(FileNames=[os.path.join(data, "ch2bet.nii.gz")])
activity = NeuroGlowReader(FileNames=[activation_path])
view = CreateRenderView()
view.ViewSize = [400, 400]
view.OrientationAxesVisibility = 0
black_background(view)
rep = Show(t1, view)
rep.SetRepresentationType("NeuroGlow Volume")
check("the NeuroGlow Volume representation is offered", rep.Representation == "NeuroGlow Volume", rep.Representation)
ColorBy(rep, ("POINTS", "intensity"))
ImportPresets(os.path.join(presets, "T1Brain.json"))
ImportPresets(os.path.join(presets, "EmissionRamp.json"))
GetColorTransferFunction("intensity").ApplyPreset("NeuroGlow T1 Brain", False)
t1_opacity = GetOpacityTransferFunction("intensity")
t1_opacity.ApplyPreset("NeuroGlow T1 Brain", False)
rep.ScalarOpacityUnitDistance = 1.0
# AL with 256 rays takes about 17 s here, several times a first frame (3-7 s with llvmpipe
# under load, possibly two render passes): the checks that a frame is drawn without waiting
# for AL must not depend on which finishes first. At 32 rays (2 s) AL sometimes won.
rep.LaoRays = 256
rep.Shade = 1
rep.Diffuse = 0.5  # beside the LAO ambient term ParaView's default 1 saturates the cortex
rep.Specular = 0.1
emission = GetColorTransferFunction("NeuroGlowEmission")
emission.ApplyPreset("NeuroGlow Emission", False)
GetOpacityTransferFunction("NeuroGlowEmission").ApplyPreset("NeuroGlow Emission", False)
rep.SetScalarBarVisibility(view, False)

view.CameraParallelProjection = 1
view.ResetCamera()
camera = view.GetActiveCamera()
camera.SetFocalPoint(0.0, -18.0, 18.0)
camera.SetPosition(0.0, -18.0, 600.0)  # from above, anterior up
camera.SetViewUp(0.0, 1.0, 0.0)
camera.SetParallelScale(110.0)
start = time.time()
Render(view)
first_frame_s = time.time() - start
rep.UpdatePropertyInformation()
check("the first frame comes before the lighting (AL in the background)",
      rep.GetPropertyValue("AmbientLightComputations") == 0, "(%.2f s)" % first_frame_s)
plain = picture(view, "representation_anatomy.png", rep)

rep.Activity = activity
rep.FmriToT1Matrix = matrix
rep.EmissionLookupTable = emission
glowing = picture(view, "representation_glow.png", rep)

# Where the glow must be: the precentral activation's world centroids, each hemisphere,
# projected through the view's camera.
image = nibabel.load(activation_path)
voxels = numpy.argwhere(image.get_fdata() > 0.3)
world = nibabel.affines.apply_affine(numpy.array(matrix).reshape(4, 4) @ image.affine, voxels)
renderer = view.GetRenderer()


def pixel_of(point):
    renderer.SetWorldPoint(point[0], point[1], point[2], 1.0)
    renderer.WorldToDisplay()
    x, y, _ = renderer.GetDisplayPoint()
    return int(round(x)), int(round(y))


difference = (glowing - plain).sum(axis=2)
for side, mask in (("left", world[:, 0] < 0), ("right", world[:, 0] > 0)):
    x, y = pixel_of(world[mask].mean(axis=0))
    block = difference[y - 1:y + 2, x - 1:x + 2].mean()
    check("the glow sits over the %s precentral gyrus" % side, block > 0.3, "(brighter by %.2f at %d,%d)" % (block, x, y))
    check("the %s glow is red-orange" % side, glowing[y, x, 0] > glowing[y, x, 2] + 0.1, str(glowing[y, x]))
x, y = pixel_of((0.0, -90.0, 20.0))  # occipital pole
check("the occipital lobe does not glow", abs(difference[y - 2:y + 3, x - 2:x + 3]).mean() < 0.05)

rep.UpdatePropertyInformation()
before = rep.GetPropertyValue("AmbientLightComputations")
GetColorTransferFunction("intensity").RGBPoints[5] = 0.2  # a colour edit
Render(view)
lit(rep)
Render(view)
rep.UpdatePropertyInformation()
after_colour = rep.GetPropertyValue("AmbientLightComputations")
points = list(t1_opacity.Points)
points[-3] = 0.5  # the densest node's opacity
t1_opacity.Points = points
start = time.time()
Render(view)  # asks for the new AL and draws with the previous one
edit_frame_s = time.time() - start
rep.UpdatePropertyInformation()
during = rep.GetPropertyValue("AmbientLightComputations")
lit(rep)
Render(view)
rep.UpdatePropertyInformation()
after_opacity = rep.GetPropertyValue("AmbientLightComputations")
check("AL computed once for the first frames", before == 1, "(%s)" % before)
check("a colour edit keeps AL", after_colour == before, "(%s)" % after_colour)
check("an opacity edit recomputes AL", after_opacity == before + 1, "(%s)" % after_opacity)
check("the frame after the edit draws the previous AL, not waiting for the new one", during == before,
      "(%s; %.2f s)" % (during, edit_frame_s))

rep.GlowClip = 1
rep.GlowClipPlane = [0.0, 0.0, -1.0, 40.0]  # keep z <= -40... i.e. cut away everything above
cut = picture(view, "representation_clip.png")
x, y = pixel_of(world[world[:, 0] < 0].mean(axis=0))
check("the context-only clip keeps the glow", cut[y, x, 0] > 0.5, str(cut[y, x]))
check("the clip removes the anatomy above it", cut.sum() < 0.8 * glowing.sum(),
      "(%.0f vs %.0f)" % (cut.sum(), glowing.sum()))

failed = results.count(False)
print("%d passed, %d failed" % (len(results) - failed, failed))
# pvbatch 5.11 aborts (GLXBadContext) if the interpreter exits with a render view alive.
Delete(view)
del view, renderer
sys.exit(1 if failed else 0)
