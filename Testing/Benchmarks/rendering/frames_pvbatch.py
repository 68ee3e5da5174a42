"""pvbatch side of the rendering benchmark: one ParaView render view (800x600), Colin27 as
the stock "Volume" representation and as the "NeuroGlow Volume", the same camera orbit for
every mode; prints one JSON line per (round, mode) with the frame times, and saves one
picture per mode. Modes run in rounds, interleaved, so that the VM's speed drift touches
them all alike.
Usage: pvbatch frames_pvbatch.py PLUGIN PRESETS T1 ACTIVITY MATRIX OUT_DIR FRAMES SHADOW_FRAMES ROUNDS
"""
import json
import os
import sys
import time

from paraview.simple import *  # noqa: F401,F403

plugin, presets, t1_path, activity_path, matrix_path, out = sys.argv[1:7]
frames, shadow_frames, rounds = (int(v) for v in sys.argv[7:10])
LoadPlugin(plugin, remote=False, ns=globals())
os.makedirs(out, exist_ok=True)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "Scripts"))
from neuroglow_fixtures import apply_neuroglow_presets, black_background  # noqa: E402

view = CreateRenderView()
view.ViewSize = [800, 600]
view.OrientationAxesVisibility = 0
black_background(view)
t1 = NeuroGlowReader(FileNames=[t1_path])
activity = NeuroGlowReader(FileNames=[activity_path])
matrix = [float(v) for v in open(matrix_path).read().split()]
rep = Show(t1, view)
rep.SetRepresentationType("Volume")
ColorBy(rep, ("POINTS", "intensity"))
emission = apply_neuroglow_presets(presets)
rep.ScalarOpacityUnitDistance = 1.0
rep.Diffuse = 0.5
rep.Specular = 0.1
rep.SetScalarBarVisibility(view, False)
rep.Activity = activity
rep.FmriToT1Matrix = matrix
rep.EmissionLookupTable = emission


def reset_camera():
    camera = view.GetActiveCamera()
    camera.SetFocalPoint(0.0, -18.0, 18.0)
    camera.SetPosition(-420.0, 260.0, 260.0)  # left, anterior, above (RAS mm)
    camera.SetViewUp(0.0, 0.0, 1.0)
    view.CameraParallelProjection = 0
    camera.SetViewAngle(30.0)


# name: (representation, shade, LAO, emission, shadow reach)
MODES = {
    "neuroglow_lao_emission": ("NeuroGlow Volume", 1, 1, 1, 0.0),
    "neuroglow_lao": ("NeuroGlow Volume", 1, 1, 0, 0.0),
    "neuroglow_plain": ("NeuroGlow Volume", 0, 0, 0, 0.0),
    "paraview_plain": ("Volume", 0, 0, 0, 0.0),
    "paraview_shaded": ("Volume", 1, 0, 0, 0.0),
    "paraview_shadows": ("Volume", 1, 0, 0, 0.5),
}


def set_mode(name):
    representation, shade, lao, glow, reach = MODES[name]
    rep.SetRepresentationType(representation)
    rep.Shade = shade
    rep.GlobalIlluminationReach = reach
    rep.VolumetricScatteringBlending = 1.0 if reach > 0 else 0.0
    if representation == "NeuroGlow Volume":
        rep.AmbientOcclusion = lao
        rep.AmbientEmission = glow
        rep.EmissionLookupTable = emission if glow else None


view.GetRenderWindow().Render()
print(json.dumps({"opengl": view.GetRenderWindow().ReportCapabilities().splitlines()[:3]}), flush=True)
for r in range(rounds):
    for name in MODES:
        set_mode(name)
        reset_camera()
        start = time.perf_counter()
        Render(view)  # first frame: shader build, uploads; NeuroGlow's lighting starts in the background
        first = time.perf_counter() - start
        lit = None
        if MODES[name][0] == "NeuroGlow Volume":
            rep.SMProxy.InvokeCommand("WaitForLighting")  # AL (+ AE) done; the frames below draw it
            lit = time.perf_counter() - start
        n = shadow_frames if MODES[name][4] > 0 else frames
        times = []
        for f in range(n):
            view.GetActiveCamera().Azimuth(360.0 / n)
            start = time.perf_counter()
            Render(view)
            times.append(time.perf_counter() - start)
        if r == 0:
            reset_camera()
            SaveScreenshot(os.path.join(out, name + ".png"), view, ImageResolution=[800, 600])
        print(json.dumps({"round": r, "mode": name, "first_frame_s": first, "lit_s": lit, "frame_s": times}),
              flush=True)

Delete(view)  # pvbatch 5.11 aborts if it exits with a render view alive
del view
