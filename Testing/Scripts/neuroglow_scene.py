"""The NeuroGlow scene for pvpython/pvbatch and the ParaView GUI: the T1 read by the
NeuroGlow reader, shown as a volume with NeuroGlow's T1 preset.

Run inside ParaView:  paraview --script=Testing/Scripts/neuroglow_scene.py
Run headless:         pvbatch Testing/Scripts/neuroglow_scene.py --png OUT.png
Environment: NEUROGLOW_SOURCE_DIR (the source tree, needed in the GUI), NEUROGLOW_T1 (default: the cached Colin27), NEUROGLOW_PLUGIN (the plugin .so,
loaded when the plugin is not already loaded, as in pvbatch), NEUROGLOW_SCENE_REPORT (a file
that gets the status line too: in the GUI, print() goes to ParaView's own output window).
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


def load_plugin():
    if "NeuroGlowReader" in globals():
        return
    plugin = os.environ.get("NEUROGLOW_PLUGIN")
    if not plugin or not os.path.exists(plugin):
        sys.exit("neuroglow_scene: set NEUROGLOW_PLUGIN to the NeuroGlow plugin (.so)")
    LoadPlugin(plugin, remote=False, ns=globals())


def show_t1(path, view):
    reader = NeuroGlowReader(registrationName=os.path.basename(path), FileNames=[path])
    reader.UpdatePipeline()
    display = Show(reader, view)
    display.SetRepresentationType("Volume")
    ColorBy(display, ("POINTS", "intensity"))
    ImportPresets(os.path.join(PRESETS, "T1Brain.json"))
    lut = GetColorTransferFunction("intensity")
    pwf = GetOpacityTransferFunction("intensity")
    lut.ApplyPreset("NeuroGlow T1 Brain", True)
    pwf.ApplyPreset("NeuroGlow T1 Brain", True)
    display.ScalarOpacityUnitDistance = 1.0
    display.Shade = 1
    display.SetScalarBarVisibility(view, False)
    return reader, display


def frame(view):
    view.OrientationAxesVisibility = 1
    view.Background = [0.0, 0.0, 0.0]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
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
    default_t1 = os.path.join(os.environ.get("NEUROGLOW_DATA", os.path.expanduser("~/.cache/neuroglow/data")), "ch2.nii.gz")
    t1 = os.environ.get("NEUROGLOW_T1", default_t1)
    if not os.path.exists(t1):
        sys.exit("neuroglow_scene: no T1 at %s (run Testing/Data/fetch-data.sh)" % t1)
    load_plugin()
    view = GetActiveViewOrCreate("RenderView")
    if png:
        view.ViewSize = [800, 600]
    reader, _ = show_t1(t1, view)
    frame(view)
    Render(view)
    bounds = reader.GetDataInformation().GetBounds()
    status = "neuroglow_scene: %s shown, world bounds (RAS mm) %s" % (t1, ", ".join("%.2f" % b for b in bounds))
    print(status)
    if os.environ.get("NEUROGLOW_SCENE_REPORT"):
        with open(os.environ["NEUROGLOW_SCENE_REPORT"], "w") as report:
            report.write(status + "\n")
    if png:
        SaveScreenshot(png, view, ImageResolution=[800, 600])
        print("neuroglow_scene: rendered to %s" % os.path.abspath(png))


main(getattr(sys, "argv", []))
