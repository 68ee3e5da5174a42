"""CLI test: `neuroglow render --brain auto` (the default) on the Colin27 T1 *with its scalp*
(ch2.nii.gz) extracts the brain, so a simulated precentral activation under the skin glows:
the glow changes many pixels, in both hemispheres, inside the brain's silhouette. With
`--brain off` the scalp hides it: the same activation changes almost no pixel (the reason for
the feature, measured here). A template folder that does not exist falls back to the whole
T1 with one loud warning line and still renders.
Usage: render_brain_cli_test.py NEUROGLOW DATA_DIR   (needs an X display: run under with-xvfb.sh)
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy
from PIL import Image

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "Scripts"))
from neuroglow_fixtures import simulated_motor_activity  # noqa: E402

neuroglow, data = sys.argv[1:3]
work = tempfile.mkdtemp(prefix="neuroglow-render-brain-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def render(name, brain, *args, template=data):
    out = os.path.join(work, name + ".png")
    run = subprocess.run([neuroglow, "render", "--t1", os.path.join(data, "ch2.nii.gz"), "--out", out, "--size",
                          "300x300", "--rays", "16", "--brain", brain, "--brain-template", template, *args],
                         capture_output=True, text=True)
    if run.returncode != 0:
        print(run.stderr)
        return None, None, run.stderr
    return numpy.asarray(Image.open(out).convert("RGB"), dtype=float) / 255.0, json.loads(run.stdout), run.stderr


activity, xfm, _ = simulated_motor_activity(neuroglow, data, work)
glow = ["--activity", activity, "--xfm", xfm]
brain, brain_report, _ = render("brain", "auto")
brain_glow, _, _ = render("brain_glow", "auto", *glow)
head, head_report, _ = render("head", "off")
head_glow, _, _ = render("head_glow", "off", *glow)
check("renders with --brain auto and off", all(x is not None for x in (brain, brain_glow, head, head_glow)))
if all(x is not None for x in (brain, brain_glow, head, head_glow)):
    check("auto extracts the brain", brain_report.get("brain") == "extracted" and head_report.get("brain") == "off",
          "(%s, %s)" % (brain_report.get("brain"), head_report.get("brain")))
    bet = 1737193  # ch2bet.nii.gz's voxels above 0
    check("of about ch2bet's size", abs(brain_report.get("brain_voxels", 0) / bet - 1.0) < 0.1,
          "(%s voxels, ch2bet %d)" % (brain_report.get("brain_voxels"), bet))
    silhouette = lambda image: image.sum(axis=2) > 0.05  # noqa: E731
    check("the brain is smaller on screen than the head", silhouette(brain).sum() < 0.85 * silhouette(head).sum(),
          "(%d vs %d pixels)" % (silhouette(brain).sum(), silhouette(head).sum()))
    changed = (brain_glow - brain).sum(axis=2) > 0.3
    hidden = (head_glow - head).sum(axis=2) > 0.3
    rows, cols = numpy.nonzero(changed)
    check("the activation glows in the brain", changed.sum() > 300, "(%d pixels)" % changed.sum())
    check("in both hemispheres", (cols < 150).sum() > 50 and (cols >= 150).sum() > 50,
          "(%d, %d)" % ((cols < 150).sum(), (cols >= 150).sum()))
    check("inside the brain's silhouette", numpy.mean(silhouette(brain)[rows, cols]) > 0.95)
    check("with --brain off the scalp hides it", hidden.sum() < 0.1 * changed.sum(),
          "(%d pixels change, %d with the brain)" % (hidden.sum(), changed.sum()))

fallback, report, stderr = render("fallback", "auto", template=os.path.join(work, "no-template-here"))
check("a missing template still renders, the whole T1, saying so once",
      fallback is not None and report.get("brain") == "unavailable" and stderr.count("WARNING") == 1 and
      "ch2.nii.gz" in stderr and head is not None and numpy.abs(fallback - head).max() < 0.02,
      "(%s; %s)" % (report and report.get("brain"), stderr.strip()))

shutil.rmtree(work)
failed = results.count(False)
print("%d passed, %d failed" % (len(results) - failed, failed))
sys.exit(1 if failed else 0)
