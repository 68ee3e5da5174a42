"""pvbatch half of the live session benchmark: a NeuroGlowSession replaying a run at its own
TR, the T1 shown as a "NeuroGlow Volume" lit by the session, and the view redrawn whenever the
session publishes a new lighting, by the Real-time fMRI panel's rule (a frame waits at least
as long as the last one took). The session's timings.jsonl
then has, per map, displayed_s (the view held the map's glow) and frame_done_s (that frame
finished). Prints one JSON line with the frame count and times.
Usage: pvbatch live_pvbatch.py PLUGIN PRESETS T1 RUN OUT_DIR WIDTHxHEIGHT
"""
import json
import os
import sys
import time

from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403

plugin, presets, t1_path, run, out, size = sys.argv[1:7]
width, height = (int(v) for v in size.split("x"))
LoadPlugin(plugin, remote=False, ns=globals())
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "Scripts"))
from neuroglow_fixtures import apply_neuroglow_presets  # noqa: E402


def status_of(session):
    session.UpdatePipeline()
    table = servermanager.Fetch(session, idx=2)
    return {table.GetColumn(c).GetName(): table.GetColumn(c).GetValue(0) for c in range(table.GetNumberOfColumns())}


view = CreateRenderView()
view.ViewSize = [width, height]
view.OrientationAxesVisibility = 0
t1 = NeuroGlowReader(FileNames=[t1_path])
rep = Show(t1, view)
rep.SetRepresentationType("NeuroGlow Volume")
ColorBy(rep, ("POINTS", "intensity"))
emission = apply_neuroglow_presets(presets)
rep.ScalarOpacityUnitDistance = 1.0
rep.Shade = 1
rep.Diffuse = 0.5
rep.Specular = 0.1
rep.SetScalarBarVisibility(view, False)
session = NeuroGlowSession(Source="replay:%s?speed=1" % run, T1FileName=t1_path, OutputFolder=out, Period=40,
                           Window=80)
rep.Activity = session
rep.EmissionLookupTable = emission
view.ResetCamera()
camera = view.GetActiveCamera()
camera.SetFocalPoint(0.0, -18.0, 18.0)
camera.SetPosition(0.0, -18.0, 600.0)
camera.SetViewUp(0.0, 1.0, 0.0)
view.CameraParallelProjection = 1
camera.SetParallelScale(110.0)
Render(view)

session.Running = 1
# As the Real-time fMRI panel draws: a new lighting is drawn at once unless the last frame
# ended less than its own duration ago (drawing takes at most half of the machine; llvmpipe
# takes ~1 s of both cores per frame here, a GPU milliseconds).
frames, seen, pending, start = [], None, False, time.time()
last_end, last_took = 0.0, 0.0
while time.time() - start < 3600:
    status = status_of(session)
    if status.get("phase", "").startswith("failed"):
        sys.exit("session failed: %s" % status["phase"])
    light = status.get("light_version")
    if light != seen:
        seen, pending = light, True
    if pending and time.time() - last_end >= last_took:
        pending = False
        t = time.time()
        # The source's output changed without a property change: its consumers must re-execute.
        session.SMProxy.MarkDirty(session.SMProxy)
        Render(view)
        last_end = time.time()
        last_took = last_end - t
        frames.append(last_took)
    elif not pending and status.get("drained") == 1:
        break
    else:
        time.sleep(0.02)
session.Running = 0
print(json.dumps({"frames": len(frames), "frame_s": frames}), flush=True)
Delete(view)  # pvbatch 5.11 aborts (GLXBadContext) if the interpreter exits with a render view alive
del view
