"""CLI test: `neuroglow render` draws the real Colin27 brain, the simulated motor activation
glows where the activation is (its world centroid, projected with the command's camera:
looking down from superior, anterior up, the head filling the view), --no-lao and --clip
change the picture, --frames times an orbit, and no frame recomputes AL.
Usage: render_cli_test.py NEUROGLOW DATA_DIR   (needs an X display: run under with-xvfb.sh)
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy
from PIL import Image

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "Scripts"))
from neuroglow_fixtures import simulated_motor_activity  # noqa: E402

neuroglow, data = sys.argv[1:3]
work = tempfile.mkdtemp(prefix="neuroglow-render-cli-")
results = []


def check(what, ok, detail=""):
    results.append(ok)
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def render(name, *args):
    out = os.path.join(work, name + ".png")
    run = subprocess.run([neuroglow, "render", "--t1", os.path.join(data, "ch2bet.nii.gz"), "--out", out,
                          "--size", "300x300", "--rays", "16", *args], capture_output=True, text=True)
    if run.returncode != 0:
        print(run.stderr)
        return None, None
    return numpy.asarray(Image.open(out).convert("RGB"), dtype=float) / 255.0, json.loads(run.stdout)


activity, xfm, _ = simulated_motor_activity(neuroglow, data, work)
glow_args = ["--activity", activity, "--xfm", xfm]

plain, _ = render("anatomy")
glowing, report = render("glow", *glow_args, "--frames", "2")
check("renders", plain is not None and glowing is not None)
if plain is not None and glowing is not None:
    difference = (glowing - plain).sum(axis=2)
    rows, cols = numpy.nonzero(difference > 0.3)
    check("something glows", len(rows) > 200, "(%d pixels)" % len(rows))
    # The glow is left and right of the midline, in the central third from front to back.
    left, right = cols < 150, cols >= 150
    check("both hemispheres glow", left.sum() > 50 and right.sum() > 50, "(%d, %d)" % (left.sum(), right.sum()))
    check("the glow is warm (red over blue)", (glowing[rows, cols, 0] - glowing[rows, cols, 2]).mean() > 0.2)
    check("the frames are timed", report.get("frames") == 2 and report.get("mean_frame_s", 0) > 0, str(report))
    check("AL computed once for all frames", report.get("al_computations") == 1, str(report))
    unlit, _ = render("no_lao", *glow_args, "--no-lao")
    # Measured over the brain's pixels (the black background would only dilute it).
    brain = plain.sum(axis=2) > 0.05
    shading = numpy.abs(unlit - glowing)[brain].mean() if unlit is not None else 0.0
    check("--no-lao changes the shading", shading > 0.015, "(mean %.4f over the brain)" % shading)
    cut, _ = render("clip", *glow_args, "--clip", "0,0,-1,-20")  # keeps z <= 20: the top of the brain goes
    check("--clip removes anatomy", cut is not None and cut.sum() < 0.9 * glowing.sum())

failed = results.count(False)
print("%d passed, %d failed" % (len(results) - failed, failed))
sys.exit(1 if failed else 0)
