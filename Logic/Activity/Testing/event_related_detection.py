#!/usr/bin/python3
"""An event-related run is found by both methods: `neuroglow simulate` (Colin27 and the AAL
precentral gyri) with a BIDS events.tsv of 2 s events of two conditions, jittered 6-12 s
apart, CNR 1 (the response's peak over the noise), no head motion; then `neuroglow
activity --events` over the whole run, GLM and restricted CCA. ROC AUC against the truth
(positives: active fraction >= 0.5; negatives: brain voxels with none), computed here from
ranks (Mann-Whitney), must reach 0.9. Also prints the 80 s sliding window's AUC.
Usage: event_related_detection.py NEUROGLOW DATA_DIR
"""
import os
import subprocess
import sys
import tempfile

import nibabel
import numpy as np
from scipy.stats import rankdata

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-events-")
rng = np.random.default_rng(11)
tr, volumes = 2.0, 200

# The design: onsets 6-12 s apart (s), alternating conditions, plus rest rows (the baseline).
events = os.path.join(work, "events.tsv")
with open(events, "w") as f:
    f.write("onset\tduration\ttrial_type\n")
    t, n = 4.0, 0
    while t < volumes * tr - 12:
        f.write("%.2f\t2\t%s\n" % (t, "finger" if n % 2 == 0 else "foot"))
        f.write("%.2f\t%.2f\trest\n" % (t + 2, 4.0))
        t += rng.uniform(6.0, 12.0)
        n += 1
run_dir = os.path.join(work, "run")
subprocess.run([neuroglow, "simulate", "--t1", os.path.join(data, "ch2.nii.gz"),
                "--atlas", os.path.join(data, "aal.nii.gz"), "--labels", "Precentral_L,Precentral_R",
                "--out", run_dir, "--events", events, "--volumes", str(volumes), "--tr", str(tr),
                "--cnr", "1", "--motion-mm", "0", "--motion-deg", "0", "--seed", "3", "--quiet"], check=True)
truth = nibabel.load(os.path.join(run_dir, "truth", "activation.nii.gz")).get_fdata()
mean = nibabel.load(os.path.join(run_dir, "run.nii.gz")).get_fdata().mean(axis=3)
brain = mean > 0.15 * np.percentile(mean, 98)
positive, negative = brain & (truth >= 0.5), brain & (truth == 0)


def auc(score):
    s = np.concatenate([score[positive], score[negative]])
    ranks = rankdata(s)
    n1, n0 = positive.sum(), negative.sum()
    return (ranks[:n1].sum() - n1 * (n1 + 1) / 2) / (n1 * n0)


failures = 0
print("%d events, %d active voxels, %d inactive brain voxels" % (n, positive.sum(), negative.sum()))
for method in ("glm", "cca"):
    for window in (["--whole-run"], ["--window", "80"]):
        out = os.path.join(work, "%s%s.nii.gz" % (method, window[0]))
        subprocess.run([neuroglow, "activity", os.path.join(run_dir, "run.nii.gz"), "--events", events,
                        "--method", method, "--out", out] + window, check=True, capture_output=True)
        score = nibabel.load(out).get_fdata()
        a = auc(score)
        whole = window[0] == "--whole-run"
        ok = a >= 0.9 or not whole
        failures += not ok
        print("%s: %s %-12s AUC %.3f%s" % ("ok  " if ok else "FAIL", method, window[0], a,
                                          " (need 0.9)" if whole else " (reported only)"))
sys.exit(1 if failures else 0)
