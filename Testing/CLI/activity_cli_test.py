#!/usr/bin/python3
"""`neuroglow activity` end to end on a small simulated run: the map finds the simulated
activation (AUC against the truth), --every-volume writes the map after each volume and
its last equals --out, p-values lie in [0, 1] and are small in the truth voxels only,
--fdr reports a threshold that passes mostly truly active voxels, and --motion with the true motion keeps detection.
Usage: activity_cli_test.py NEUROGLOW DATA_DIR
"""
import glob
import os
import re
import subprocess
import sys
import tempfile

import nibabel
import numpy as np

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-activity-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def auc(score, truth, brain):
    pos, neg = score[truth >= 0.5], score[(truth == 0) & brain]
    return float(np.mean(pos[:, None] > neg[None, ::7]))  # every 7th negative: enough, fast


sim = os.path.join(work, "sim")
subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data,
                "--labels", "Precentral_L,Precentral_R", "--out", sim, "--volumes", "60", "--cnr", "2",
                "--matrix", "48,48,16", "--voxel", "4.5", "--quiet"], check=True)
run = os.path.join(sim, "run.nii.gz")
truth = nibabel.load(os.path.join(sim, "truth", "activation.nii.gz")).get_fdata()
mean = nibabel.load(run).get_fdata().mean(axis=3)
brain = mean > 0.15 * np.percentile(mean, 98)

every = os.path.join(work, "every")
out, pmap = os.path.join(work, "map.nii.gz"), os.path.join(work, "p.nii.gz")
printed = subprocess.run([neuroglow, "activity", run, "--period", "40", "--out", out, "--pvalue", pmap,
                          "--every-volume", every, "--fdr", "0.05",
                          "--motion", os.path.join(sim, "truth", "motion.tsv")],
                         check=True, capture_output=True, text=True).stdout
value = nibabel.load(out).get_fdata()
p = nibabel.load(pmap).get_fdata()
maps = sorted(glob.glob(os.path.join(every, "map_*.nii.gz")))
check("one map per volume", len(maps) == 60, "(%d)" % len(maps))
check("the last per-volume map is the final map", np.array_equal(nibabel.load(maps[-1]).get_fdata(), value))
check("early maps are empty until the window has enough volumes", np.all(nibabel.load(maps[3]).get_fdata() == 0))
score = auc(value, truth, brain)
check("the realigned CCA map finds the activation", score > 0.85, "(AUC %.3f)" % score)
check("p-values lie in [0, 1]", p.min() >= 0 and p.max() <= 1)
# p-values on a run without head motion (residual motion makes the noise look strongly
# autocorrelated, which rightly shrinks the effective sample size and the significance).
still = os.path.join(work, "still")
subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data,
                "--labels", "Precentral_L,Precentral_R", "--out", still, "--volumes", "60", "--cnr", "2",
                "--matrix", "48,48,16", "--voxel", "4.5", "--motion-mm", "0", "--motion-deg", "0", "--quiet"], check=True)
printed = subprocess.run([neuroglow, "activity", os.path.join(still, "run.nii.gz"), "--period", "40", "--out", out,
                          "--pvalue", pmap, "--fdr", "0.05"], check=True, capture_output=True, text=True).stdout
value, p = nibabel.load(out).get_fdata(), nibabel.load(pmap).get_fdata()
truth_still = nibabel.load(os.path.join(still, "truth", "activation.nii.gz")).get_fdata()
tested = p < 1
active, quiet = tested & (truth_still >= 0.5), tested & (truth_still == 0)
check("p is small in the truth voxels and not outside",
      np.median(p[active]) < 0.01 and np.median(p[quiet]) > 0.2,
      "(median p %.2g inside, %.2g outside)" % (np.median(p[active]), np.median(p[quiet])))
found = re.search(r"FDR q = 0.05: p <= [0-9.e-]+, ([0-9]+) of [0-9]+ brain voxels", printed)
check("the FDR threshold is reported", found, printed.splitlines()[0])
passing = int(found.group(1)) if found else 0
check("voxels pass FDR q = 0.05, most of them truly active", passing > 20 and np.mean(truth_still[p <= np.sort(p.ravel())[passing - 1]] > 0) > 0.8,
      "(%d voxels)" % passing)

glm = os.path.join(work, "glm.nii.gz")
subprocess.run([neuroglow, "activity", run, "--period", "40", "--method", "glm", "--out", glm,
                "--motion", os.path.join(sim, "truth", "motion.tsv")], check=True, capture_output=True)
score_glm = auc(nibabel.load(glm).get_fdata(), truth, brain)
check("the GLM map finds the activation too", score_glm > 0.8, "(AUC %.3f)" % score_glm)

subprocess.run(["rm", "-rf", work])
print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
