"""The NeuroGlow scene for pvpython/pvbatch and the ParaView GUI: the T1 read by the
NeuroGlow reader, shown as a "NeuroGlow Volume" with NeuroGlow's T1 preset, glowing with a
simulated motor activation (the `neuroglow simulate` truth over the precentral gyri, on
its EPI grid, at a typical correlation of 0.6).

Run inside ParaView:  paraview --script=Testing/Scripts/neuroglow_scene.py
Run headless:         pvbatch Testing/Scripts/neuroglow_scene.py --png OUT.png
Live demo (GUI):      NEUROGLOW_LIVE=1 paraview --script=Testing/Scripts/neuroglow_scene.py
  a simulated 120-volume motor run (Colin27) replayed at 4x into a NeuroGlowSession that
  lights the T1; the Real-time fMRI panel follows it (status, motion) and redraws the views;
  the glow starts once the 80 s window is full (20 s at 4x).
Environment: NEUROGLOW_SOURCE_DIR (the source tree, needed in the GUI), NEUROGLOW_T1 (default: the cached Colin27),
NEUROGLOW_CLI (the neuroglow command, default: on PATH; without it no glow), NEUROGLOW_PLUGIN (the plugin .so,
loaded when the plugin is not already loaded, as in pvbatch), NEUROGLOW_SCENE_REPORT (a file
that gets the status line too: in the GUI, print() goes to ParaView's own output window),
NEUROGLOW_LIVE_FOLDER (the live demo's simulated run and session folder, default: a new
temporary folder).
"""
import os
import sys

from paraview.simple import *  # noqa: F401,F403 (ParaView's scripting API)

# ParaView's GUI runs --script without __file__: then NEUROGLOW_SOURCE_DIR says where we are.
if "__file__" in globals():
    SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
else:
    SOURCE = os.environ.get("NEUROGLOW_SOURCE_DIR", os.getcwd())
PRESETS = os.path.join(SOURCE, "Resources", "Presets")
sys.path.insert(0, os.path.join(SOURCE, "Testing", "Scripts"))
from neuroglow_fixtures import apply_neuroglow_presets, black_background, simulated_motor_activity  # noqa: E402


def load_plugin():
    if "NeuroGlowReader" in globals():
        return
    plugin = os.environ.get("NEUROGLOW_PLUGIN")
    if not plugin or not os.path.exists(plugin):
        sys.exit("neuroglow_scene: set NEUROGLOW_PLUGIN to the NeuroGlow plugin (.so)")
    LoadPlugin(plugin, remote=False, ns=globals())


def simulated_activation(t1, data):
    """The truth activation of a simulated motor run (scaled to 0.6) and its fMRI->T1 matrix,
    or (None, why) when the neuroglow command or the atlas is missing."""
    import shutil
    import tempfile
    cli = os.environ.get("NEUROGLOW_CLI") or shutil.which("neuroglow")
    atlas = os.path.join(data, "aal.nii.gz")
    if not cli or not os.path.exists(atlas) or not os.path.exists(os.path.join(data, "ch2.nii.gz")):
        return None, "no glow: set NEUROGLOW_CLI and fetch the data (ch2, aal) for the simulated activation"
    path, _, matrix = simulated_motor_activity(cli, data, tempfile.mkdtemp(prefix="neuroglow-scene-"))
    return (path, matrix), "glowing with a simulated motor activation"


def live_session(data, t1):
    """A NeuroGlowSession replaying a simulated motor run at 4x (its map is the activity)."""
    import shutil
    import subprocess
    import tempfile
    cli = os.environ.get("NEUROGLOW_CLI") or shutil.which("neuroglow")
    if not cli:
        sys.exit("neuroglow_scene: the live demo needs NEUROGLOW_CLI (it simulates the run)")
    # NEUROGLOW_LIVE_FOLDER: where the simulated run and the session go (a test knows them then).
    work = os.environ.get("NEUROGLOW_LIVE_FOLDER") or tempfile.mkdtemp(prefix="neuroglow-live-")
    os.makedirs(work, exist_ok=True)
    # A cooperative subject (0.5 mm, 0.5 degrees of head motion at most) with a clear motor
    # response (CNR 3): the glow's default threshold is FDR q 0.05, and under the simulator's
    # default 1.5 mm the noise's autocorrelation leaves q 0.05 little to show in an 80 s
    # window (Testing/Benchmarks/activity/motion_nuisance.md).
    subprocess.run([cli, "simulate", "--t1", os.path.join(data, "ch2.nii.gz"), "--atlas",
                    os.path.join(data, "aal.nii.gz"), "--labels", "Precentral_L,Precentral_R", "--volumes", "120",
                    "--cnr", "3", "--motion-mm", "0.5", "--motion-deg", "0.5", "--out", os.path.join(work, "sim"),
                    "--quiet"], check=True)
    session = NeuroGlowSession(registrationName="live session",
                               Source="replay:%s?speed=4" % os.path.join(work, "sim", "run.nii.gz"),
                               T1FileName=t1, OutputFolder=os.path.join(work, "session"), Period=40, Window=80)
    # The session lights its maps (AL, cE, AE on a thread of its own); the view draws that.
    return session, "live demo session replaying a simulated motor run at 4x; exports in %s" % (
        os.path.join(work, "session"))


def show_t1(path, view, activation=None):
    reader = NeuroGlowReader(registrationName=os.path.basename(path), FileNames=[path])
    reader.UpdatePipeline()
    display = Show(reader, view)
    display.SetRepresentationType("NeuroGlow Volume")
    ColorBy(display, ("POINTS", "intensity"))
    emission = apply_neuroglow_presets(PRESETS, emission=bool(activation))
    display.ScalarOpacityUnitDistance = 1.0
    display.Shade = 1
    display.Diffuse = 0.5  # beside the LAO ambient term ParaView's default 1 saturates
    display.Specular = 0.1
    display.SetScalarBarVisibility(view, False)
    if activation:
        activity, matrix = activation
        if isinstance(activity, str):
            activity = NeuroGlowReader(registrationName="activity", FileNames=[activity])
        display.Activity = activity
        if matrix:
            display.FmriToT1Matrix = matrix  # a live session's comes from its co-registration
        display.EmissionLookupTable = emission
    return reader, display


def frame(view):
    view.OrientationAxesVisibility = 1
    black_background(view)
    view.ResetCamera()
    camera = view.GetActiveCamera()
    camera.SetViewUp(0, 0, 1)
    camera.SetPosition(-400, 300, 150)  # left, anterior, above (RAS mm)
    camera.SetFocalPoint(0, -18, 18)
    view.ResetCamera()
    camera.Dolly(1.3)


def main(argv):
    png = None
    if "--png" in argv:
        png = argv[argv.index("--png") + 1]
    data = os.environ.get("NEUROGLOW_DATA", os.path.expanduser("~/.cache/neuroglow/data"))
    default_t1 = os.path.join(data, "ch2bet.nii.gz")  # the brain without the scalp
    t1 = os.environ.get("NEUROGLOW_T1", default_t1)
    if not os.path.exists(t1):
        sys.exit("neuroglow_scene: no T1 at %s (run Testing/Data/fetch-data.sh)" % t1)
    load_plugin()
    view = GetActiveViewOrCreate("RenderView")
    if png:
        view.ViewSize = [800, 600]
    live = os.environ.get("NEUROGLOW_LIVE") == "1" and not png
    if live:
        session, glow_status = live_session(data, t1)
        activation = (session, None)
    else:
        activation, glow_status = simulated_activation(t1, data)
    reader, _ = show_t1(t1, view, activation)
    frame(view)
    Render(view)
    bounds = reader.GetDataInformation().GetBounds()
    status = "neuroglow_scene: %s shown, world bounds (RAS mm) %s; %s" % (
        t1, ", ".join("%.2f" % b for b in bounds), glow_status)
    print(status)
    if os.environ.get("NEUROGLOW_SCENE_REPORT"):
        with open(os.environ["NEUROGLOW_SCENE_REPORT"], "w") as report:
            report.write(status + "\n")
    if live:
        session.Running = 1  # the Real-time fMRI panel follows it and redraws the views
    if png:
        SaveScreenshot(png, view, ImageResolution=[800, 600])
        print("neuroglow_scene: rendered to %s" % os.path.abspath(png))


main(getattr(sys, "argv", []))
