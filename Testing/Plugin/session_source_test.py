"""pvbatch test: the NeuroGlowSession source runs a replay of a simulated motor run at 10x
speed from ParaView's own proxies: updated while it runs, its status goes live and counts
up; stopped at the end, every volume was recorded, the motion table has a row per volume,
and the final activity map (output 0, fetched to the client) finds the simulated activation
(AUC against the truth, numpy only). Resumed in the same folder, it refills its window from
the recording, takes no volume twice and ends with the same map. A source that cannot start
says why in its status.
Usage: pvbatch session_source_test.py PLUGIN NEUROGLOW DATA_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403
from vtk.util.numpy_support import vtk_to_numpy

plugin, neuroglow, data = sys.argv[1:4]
LoadPlugin(plugin, remote=False, ns=globals())
results = []
work = tempfile.mkdtemp(prefix="neuroglow-pv-session-")


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def status_of(session):
    session.UpdatePipeline()
    table = servermanager.Fetch(session, idx=2)
    row = {}
    for c in range(table.GetNumberOfColumns()):
        column = table.GetColumn(c)
        row[column.GetName()] = column.GetValue(0)
    return row


sim = os.path.join(work, "sim")
volumes = 60
subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data,
                "--labels", "Precentral_L,Precentral_R", "--out", sim, "--volumes", str(volumes), "--cnr", "3",
                "--motion-mm", "0.5", "--motion-deg", "0.5", "--quiet"], check=True)  # as the live demo's subject
out = os.path.join(work, "session")
session = NeuroGlowSession(Source="replay:%s?speed=10" % os.path.join(sim, "run.nii.gz"),
                           T1FileName="%s/ch2.nii.gz" % data, OutputFolder=out, Period=40, Window=80)
session.Running = 1
seen_live, counts = False, []
deadline = time.time() + 300
drained = False
while time.time() < deadline and not drained:
    status = status_of(session)
    seen_live = seen_live or status.get("phase") == "live"
    counts.append(status.get("processed", 0))
    drained = status.get("drained") == 1
    time.sleep(0.25)
check("the status goes live while the replay runs", seen_live)
check("and says when the replay has been processed to its end", drained)
check("the processed count only goes up", all(b >= a for a, b in zip(counts, counts[1:])) and counts[-1] == volumes,
      "(%d updates, last %s)" % (len(counts), counts[-1]))
session.Running = 0
status = status_of(session)
check("every volume was recorded", status.get("recorded") == volumes and
      len([f for f in os.listdir(os.path.join(out, "recording")) if f.startswith("vol_")]) == volumes,
      "(%s)" % status.get("recorded"))
motion = servermanager.Fetch(session, idx=1)
check("the motion table has a row per volume", motion.GetNumberOfRows() == volumes, "(%d)" % motion.GetNumberOfRows())

# The final map: the exported activity.nii.gz is the final window's; output 0 the last shown.
import nibabel  # noqa: E402  (Debian's python3-nibabel, on pvbatch's path)
truth = nibabel.load(os.path.join(sim, "truth", "activation.nii.gz")).get_fdata()
run = np.asarray(nibabel.load(os.path.join(sim, "run.nii.gz")).dataobj)
mean = run.mean(axis=3)
brain = mean > 0.15 * np.percentile(mean, 98)
image = servermanager.Fetch(session, idx=0)
dims = image.GetDimensions()
shown = vtk_to_numpy(image.GetPointData().GetArray("activity")).reshape(dims[::-1]).transpose(2, 1, 0)
check("output 0 is the map on the fMRI grid", tuple(dims) == truth.shape, "(%s)" % (dims,))
matrix = vtk_to_numpy(image.GetFieldData().GetArray("fmri_to_t1")).reshape(4, 4)
true_xfm = np.loadtxt(os.path.join(sim, "truth", "fmri_to_t1.txt"))
check("its field data carries the co-registration", np.abs(matrix[:3, 3] - true_xfm[:3, 3]).max() < 2.0,
      "(%.2f mm from the simulated fMRI->T1)" % np.abs(matrix[:3, 3] - true_xfm[:3, 3]).max())
final = nibabel.load(os.path.join(out, "activity.nii.gz")).get_fdata()
pos, neg = final[(truth > 0) & brain], final[(truth == 0) & brain]
score = float(np.mean(pos[:, None] > neg[None, ::7]))
check("the final activity map finds the simulated activation", score > 0.85, "(AUC %.3f)" % score)
whole = nibabel.load(os.path.join(out, "activity_whole_run.nii.gz")).get_fdata()
pos, neg = whole[(truth > 0) & brain], whole[(truth == 0) & brain]
whole_score = float(np.mean(pos[:, None] > neg[None, ::7]))
check("the whole-run map (the main export) finds it at least as well", whole_score > max(0.85, score - 0.01),
      "(AUC %.3f, window %.3f)" % (whole_score, score))
hits = shown[(truth > 0.5) & brain]
check("the shown map glows in the activation and hardly outside it",
      np.mean(hits > 0) > 0.3 and np.mean(shown[(truth == 0) & brain] > 0) < 0.05,
      "(%.2f of active voxels shown, %.3f of the rest)" % (np.mean(hits > 0), np.mean(shown[(truth == 0) & brain] > 0)))

# Resume (after a crash, from the panel): the same source into the same session folder. The
# recorded volumes refill the window; the replay's volumes are the recorded ones again, so
# none is taken twice, and the final map is the first session's.
first_map = np.asarray(nibabel.load(os.path.join(out, "activity.nii.gz")).dataobj).copy()
resumed = NeuroGlowSession(Source="replay:%s?speed=10" % os.path.join(sim, "run.nii.gz"),
                           T1FileName="%s/ch2.nii.gz" % data, OutputFolder=out, Period=40, Window=80, Resume=1)
resumed.Running = 1
deadline = time.time() + 300
drained = False
while time.time() < deadline and not drained:
    drained = status_of(resumed).get("drained") == 1
    time.sleep(0.25)
check("a resumed session says when its replay has been processed to its end", drained)
resumed.Running = 0
status = status_of(resumed)
check("a resumed session refills its window from the recording", status.get("refilled") == volumes and
      not status.get("phase", "").startswith("failed"), "(%s refilled, phase %s)" % (status.get("refilled"), status.get("phase")))
logged = [json.loads(l) for l in open(os.path.join(out, "recording", "session.jsonl"))]
indices = [l["index"] for l in logged if l.get("event") == "volume"]
check("and takes no volume twice", sorted(indices) == list(range(volumes)) and
      len([f for f in os.listdir(os.path.join(out, "recording")) if f.startswith("vol_")]) == volumes,
      "(%d volume lines)" % len(indices))
again = np.asarray(nibabel.load(os.path.join(out, "activity.nii.gz")).dataobj)
check("its final map is the uninterrupted session's", again.shape == first_map.shape and
      float(np.abs(again - first_map).max()) < 1e-5, "(largest difference %.2g)" % float(np.abs(again - first_map).max()))
not_there = NeuroGlowSession(Source="replay:%s" % os.path.join(sim, "run.nii.gz"), T1FileName="%s/ch2.nii.gz" % data,
                             OutputFolder=os.path.join(work, "never-recorded"), Resume=1)
not_there.Running = 1
phase = status_of(not_there).get("phase", "")
check("resuming a folder without a session says so and starts nothing", phase.startswith("failed:"), "(%s)" % phase)

bad = NeuroGlowSession(Source="folder:%s/absent" % work, T1FileName="%s/ch2.nii.gz" % data,
                       OutputFolder=os.path.join(work, "bad"))
bad.Running = 1
phase = status_of(bad).get("phase", "")
check("a source that cannot start says why in the status", phase.startswith("failed:") and "no such folder" in phase,
      "(%s)" % phase)

shutil.rmtree(work)
print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
