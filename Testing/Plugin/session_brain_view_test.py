"""pvbatch test: a NeuroGlowSession whose T1 is the Colin27 head *with its scalp* (ch2.nii.gz)
extracts the brain (BrainExtraction, on by default) and hands it out: output 3 is the brain
alone on the T1 grid, and its map (output 0) brings that T1 to the NeuroGlow Volume
representation, which draws it in place of the reader's head. So the view of the reader's
ch2 with the session's map shows the brain (smaller on screen than the head drawn without
the session) and the glow of the simulated precentral activation over its projection: the
pixels that differ from the same brain drawn without the map (output 3 shown alone).
Usage: pvbatch session_brain_view_test.py PLUGIN NEUROGLOW DATA_DIR SOURCE_DIR OUT_DIR
"""
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy
import paraview.simple
from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util.numpy_support import vtk_to_numpy

plugin, neuroglow, data, source, out = sys.argv[1:6]
sys.path.insert(0, os.path.join(source, "Testing", "Scripts"))
from neuroglow_fixtures import black_background, import_preset  # noqa: E402
LoadPlugin(plugin, remote=False, ns=globals())
paraview.simple._DisableFirstRenderCameraReset()  # every view keeps the camera placed below
presets = os.path.join(source, "Resources", "Presets")
os.makedirs(out, exist_ok=True)
work = tempfile.mkdtemp(prefix="neuroglow-pv-brain-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def status_of(session):
    session.UpdatePipeline()
    table = servermanager.Fetch(session, idx=2)
    return {table.GetColumn(c).GetName(): table.GetColumn(c).GetValue(0) for c in range(table.GetNumberOfColumns())}


sim = os.path.join(work, "sim")
subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data,
                "--labels", "Precentral_L,Precentral_R", "--out", sim, "--volumes", "60", "--cnr", "3", "--motion-mm", "0.5",
                "--motion-deg", "0.5", "--quiet"],
               check=True)
session = NeuroGlowSession(Source="replay:%s?speed=10" % os.path.join(sim, "run.nii.gz"),
                           T1FileName="%s/ch2.nii.gz" % data, OutputFolder=os.path.join(work, "session"),
                           Period=40, Window=80, BrainTemplate=data)
check("brain extraction is on by default", session.BrainExtraction == 1)
session.Running = 1
deadline, status = time.time() + 300, {}
while time.time() < deadline and status.get("drained") != 1:
    status = status_of(session)
    time.sleep(0.25)
check("the replay is processed to its end", status.get("drained") == 1, "(%s)" % status.get("phase"))

brain = servermanager.Fetch(session, idx=3)
dims = brain.GetDimensions()
voxels = vtk_to_numpy(brain.GetPointData().GetArray("intensity"))
inside = int((voxels != 0).sum())
check("output 3 is the brain alone on the T1 grid", tuple(dims) == (181, 217, 181) and 1.4e6 < inside < 2.1e6,
      "(%s, %d voxels not 0; ch2bet has 1737193)" % (dims, inside))


def styled(rep):
    rep.SetRepresentationType("NeuroGlow Volume")
    ColorBy(rep, ("POINTS", "intensity"))
    GetColorTransferFunction("intensity").ApplyPreset("NeuroGlow T1 Brain", False)
    GetOpacityTransferFunction("intensity").ApplyPreset("NeuroGlow T1 Brain", False)
    rep.ScalarOpacityUnitDistance = 1.0
    rep.LaoRays = 16
    rep.Shade = 1
    rep.Diffuse = 0.5
    rep.Specular = 0.1
    rep.SetScalarBarVisibility(rep_view[0], False)


def picture(view, rep, name, lit_by_session=False):
    place_camera(view)
    Render(view)
    rep.SMProxy.InvokeCommand("WaitForLighting")  # its own lighting
    if lit_by_session:  # the session relights for what this view draws with: wait for it
        deadline, seen = time.time() + 60, None
        while time.time() < deadline:
            state = status_of(session)
            now = (state.get("light_version"), state.get("light_fraction"))
            if now == seen and now[1] == 1:
                break
            seen = now
            Render(view)
            time.sleep(1.0)
    Render(view)
    path = os.path.join(out, name)
    SaveScreenshot(path, view, ImageResolution=[300, 300])
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    return vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3].astype(float) / 255.0


def view_from_above():
    view = CreateRenderView()
    view.ViewSize = [300, 300]
    view.OrientationAxesVisibility = 0
    black_background(view)
    return view


def place_camera(view):  # after Show, which resets the camera of a new view
    view.CameraParallelProjection = 1
    view.ResetCamera()
    camera = view.GetActiveCamera()
    camera.SetFocalPoint(0.0, -18.0, 18.0)
    camera.SetPosition(0.0, -18.0, 600.0)  # from above, anterior up
    camera.SetViewUp(0.0, 1.0, 0.0)
    camera.SetParallelScale(110.0)


import_preset(presets, "T1Brain.json", "NeuroGlow T1 Brain")
import_preset(presets, "EmissionRamp.json", "NeuroGlow Emission")
emission = GetColorTransferFunction("NeuroGlowEmission")
emission.ApplyPreset("NeuroGlow Emission", False)
GetOpacityTransferFunction("NeuroGlowEmission").ApplyPreset("NeuroGlow Emission", False)
head = NeuroGlowReader(FileNames=[os.path.join(data, "ch2.nii.gz")])
map_image = servermanager.Fetch(session, idx=0)
matrix = [float(v) for v in vtk_to_numpy(map_image.GetFieldData().GetArray("fmri_to_t1"))]
levels = vtk_to_numpy(map_image.GetPointData().GetArray("activity"))
check("the session's last map glows somewhere", (levels > 0).sum() > 20, "(%d voxels shown)" % (levels > 0).sum())

rep_view = [view_from_above()]  # one view, its representations shown one at a time
whole = Show(head, rep_view[0])
styled(whole)
head_picture = picture(rep_view[0], whole, "brain_view_head.png")
Hide(head, rep_view[0])

lit_head = NeuroGlowReader(FileNames=[os.path.join(data, "ch2.nii.gz")])
shown = Show(lit_head, rep_view[0])
styled(shown)
shown.Activity = OutputPort(session, 0)
shown.FmriToT1Matrix = matrix
shown.EmissionLookupTable = emission
session_picture = picture(rep_view[0], shown, "brain_view_session.png", lit_by_session=True)
print("status:", {k: v for k, v in status_of(session).items() if k in ("maps", "shown_map", "lit_map", "last_log")})
Hide(lit_head, rep_view[0])

alone = Show(OutputPort(session, 3), rep_view[0])
styled(alone)
brain_picture = picture(rep_view[0], alone, "brain_view_brain.png")

silhouette = lambda image: image.sum(axis=2) > 0.05  # noqa: E731
check("with the session's map the view shows the brain, not the head",
      silhouette(session_picture).sum() < 0.85 * silhouette(head_picture).sum() and
      abs(int(silhouette(session_picture).sum()) - int(silhouette(brain_picture).sum())) <
      0.05 * silhouette(brain_picture).sum(),
      "(%d pixels; head %d, brain alone %d)" % (silhouette(session_picture).sum(), silhouette(head_picture).sum(),
                                               silhouette(brain_picture).sum()))
glow = (session_picture - brain_picture).sum(axis=2) > 0.3
rows, cols = numpy.nonzero(glow)
check("the activation glows in it, in both hemispheres", glow.sum() > 100 and (cols < 150).sum() > 30 and
      (cols >= 150).sum() > 30, "(%d pixels: %d, %d)" % (glow.sum(), (cols < 150).sum(), (cols >= 150).sum()))
# The precentral gyri lie in the middle third from front to back (rows: VTK's bottom = posterior).
check("over the precentral gyri (the middle of the brain from front to back)",
      glow.sum() > 0 and 0.3 < numpy.mean(rows) / 300.0 < 0.75, "(mean row %.0f of 300)" % numpy.mean(rows))
session.Running = 0
print("".join(l for l in open(os.path.join(work, "session", "session.log")) if "lit" in l or "brain" in l or "Glow" in l))
shutil.rmtree(work)
# pvbatch 5.11 aborts (GLXBadContext) if the interpreter exits with a render view alive.
Delete(rep_view[0])
del rep_view
print("%d passed, %d failed" % (results.count(True), results.count(False)))
sys.exit(0 if all(results) else 1)
