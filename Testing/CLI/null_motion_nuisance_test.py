#!/usr/bin/python3
"""`neuroglow activity --whole-run --nuisance motion,drift` on a simulated null run (no
activation) with 0.5 mm / 0.5 degrees of head motion, realigned with NeuroGlow's own
estimates: with 16 regressors in the model the noise's autocorrelation is still seen (its
lag-1 estimate stays near that of the run with the drift alone, not near 0) and the share of
brain voxels at p < 0.05 stays near 5%, for the CCA and the GLM.

Why: the noise estimate solves one equation per lag, and with many regressors those of the
highest lags are nearly singular. Solving them anyway gave a nonsense autocorrelation that had
to be shrunk to white (lag-1 0.008 against 0.62), and then 37% of this null run's brain at
p < 0.05 for the CCA (7.4x nominal).
Usage: null_motion_nuisance_test.py NEUROGLOW DATA_DIR
"""
import os
import re
import subprocess
import sys
import tempfile

import nibabel
import numpy as np

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-null-motion-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def run(*args):
    return subprocess.run([neuroglow, *args], check=True, capture_output=True, text=True).stdout


sim = os.path.join(work, "sim")
run("simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data, "--labels", "", "--out", sim,
    "--volumes", "100", "--motion-mm", "0.5", "--motion-deg", "0.5", "--quiet")
run("motion-correct", os.path.join(sim, "run.nii.gz"), "--out", os.path.join(sim, "mc"))
mean = np.asarray(nibabel.load(os.path.join(sim, "run.nii.gz")).dataobj, dtype=float).mean(axis=3)
brain = mean > 0.15 * np.percentile(mean, 98)
for method in ("cca", "glm"):
    lag1 = {}
    for nuisance in ("drift", "motion,drift"):
        p = os.path.join(work, "p-%s-%s.nii.gz" % (method, nuisance))
        printed = run("activity", os.path.join(sim, "run.nii.gz"), "--period", "40", "--method", method, "--whole-run",
                      "--motion", os.path.join(sim, "mc", "motion.tsv"), "--nuisance", nuisance,
                      "--out", os.path.join(work, "map.nii.gz"), "--pvalue", p)
        lag1[nuisance] = float(re.search(r"noise AR1 ([-0-9.e]+)", printed).group(1))
    fpr = np.mean(np.asarray(nibabel.load(p).dataobj)[brain] < 0.05)
    check("%s: the noise's lag-1 with motion regressors stays near the drift-only estimate" % method,
          lag1["motion,drift"] > 0.6 * lag1["drift"], "(%.3f against %.3f)" % (lag1["motion,drift"], lag1["drift"]))
    check("%s: the null run's FPR at p < 0.05 with motion and drift regressed is near 5%%" % method,
          0.03 < fpr < 0.08, "(%.4f)" % fpr)

print("%d passed, %d failed" % (results.count(True), results.count(False)))
sys.exit(0 if all(results) else 1)
