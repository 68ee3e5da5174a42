"""CLI test: `neuroglow session --headless` with the Colin27 T1 *with its scalp* (ch2.nii.gz)
extracts the brain before the live phase (said in session.log), exports brain_mask.nii.gz on
the T1 grid (Dice >= 0.9 against ch2bet, computed here with numpy) and t1_to_template.txt
(4x4, near the identity for Colin27 itself), and keeps `brain` in session_command.json; with
`--brain off` it shows the whole T1 and exports no mask. (The glow in the extracted brain, as
a view draws it: Testing/Plugin/session_brain_view_test.py.)
Usage: session_brain_cli_test.py NEUROGLOW DATA_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import nibabel
import numpy as np

neuroglow, data = sys.argv[1:3]
work = tempfile.mkdtemp(prefix="neuroglow-session-brain-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


sim = os.path.join(work, "sim")
volumes = 30
subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data,
                "--labels", "Precentral_L,Precentral_R", "--out", sim, "--volumes", str(volumes), "--cnr", "3",
                "--quiet"], check=True)
out = os.path.join(work, "session")
printed = subprocess.run([neuroglow, "session", "--headless", "--source",
                          "replay:%s?speed=20" % os.path.join(sim, "run.nii.gz"), "--t1", "%s/ch2.nii.gz" % data,
                          "--brain-template", data, "--period", "40", "--window", "40", "--out", out],
                         capture_output=True, text=True)
if printed.returncode != 0:
    print(printed.stderr)
    raise SystemExit("session failed")

log = open(os.path.join(out, "session.log")).read()
check("the session says it extracted the brain", "brain extraction:" in log and "voxels" in log,
      "(%s)" % [l for l in log.splitlines() if "brain extraction" in l][-1:])
options = json.load(open(os.path.join(out, "session_command.json")))
check("session_command.json keeps the choice (a resume shows the same)", options.get("brain") == "auto" and
      options.get("brain_template") == data, "(%s, %s)" % (options.get("brain"), options.get("brain_template")))
t1 = nibabel.load(os.path.join(data, "ch2.nii.gz"))
bet = np.asarray(nibabel.load(os.path.join(data, "ch2bet.nii.gz")).dataobj) > 0
mask_file = os.path.join(out, "brain_mask.nii.gz")
check("brain_mask.nii.gz is exported", os.path.exists(mask_file))
if os.path.exists(mask_file):
    mask_image = nibabel.load(mask_file)
    mask = np.asarray(mask_image.dataobj)
    check("on the T1 grid, 0 and 1", mask.shape == t1.shape and np.allclose(mask_image.affine, t1.affine) and
          set(np.unique(mask)) <= {0, 1}, "(%s)" % (mask.shape,))
    inside = mask > 0
    dice = 2.0 * np.logical_and(inside, bet).sum() / (inside.sum() + bet.sum())
    check("Dice >= 0.9 against ch2bet", dice >= 0.9, "(%.4f)" % dice)
affine_file = os.path.join(out, "t1_to_template.txt")
check("t1_to_template.txt is exported", os.path.exists(affine_file))
if os.path.exists(affine_file):
    m = np.loadtxt(affine_file)
    corners = np.array([[x, y, z, 1.0] for x in (-70, 70) for y in (-100, 70) for z in (-50, 80)]).T
    moved = np.abs((m - np.eye(4)) @ corners)[:3].max()
    check("4x4 and near the identity for Colin27 itself", m.shape == (4, 4) and moved < 2.0,
          "(a brain corner moves %.2f mm)" % moved)

off = os.path.join(work, "off")
printed = subprocess.run([neuroglow, "session", "--headless", "--source",
                          "replay:%s?speed=20" % os.path.join(sim, "run.nii.gz"), "--t1", "%s/ch2.nii.gz" % data,
                          "--brain", "off", "--count", "3", "--period", "40", "--window", "40", "--out", off],
                         capture_output=True, text=True)
check("with --brain off: no extraction, no mask, and the choice kept",
      printed.returncode == 0 and "brain extraction" not in open(os.path.join(off, "session.log")).read() and
      not os.path.exists(os.path.join(off, "brain_mask.nii.gz")) and
      json.load(open(os.path.join(off, "session_command.json"))).get("brain") == "off")

shutil.rmtree(work)
failed = results.count(False)
print("%d passed, %d failed" % (len(results) - failed, failed))
sys.exit(1 if failed else 0)
