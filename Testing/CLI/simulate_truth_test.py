#!/usr/bin/python3
"""`neuroglow simulate` with motor labels, checked with nibabel and numpy only (independent
of NeuroGlow's code): in the truth voxels the time course follows the paradigm, outside it
does not; truth/motion.tsv has one row per volume in run.nii.gz, the first the identity;
dropped volumes are left out and listed; the same seed gives the same bytes.
Usage: simulate_truth_test.py NEUROGLOW DATA_DIR
"""
import hashlib
import os
import subprocess
import sys
import tempfile

import nibabel
import numpy as np

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-sim-")
results = []


def check(what, ok, detail=""):
    results.append(ok)
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def simulate(out, *extra):
    subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data,
                    "--atlas", "%s/aal.nii.gz" % data, "--labels", "Precentral_L,Precentral_R",
                    "--out", out, "--quiet"] + list(extra), check=True)


def hrf_regressor(times, period):
    # Canonical double gamma (SPM: peaks 6 s / 16 s, ratio 1/6) convolved with the boxcar.
    from scipy.stats import gamma
    dt = 0.1
    grid = np.arange(0, times[-1] + 40, dt)
    box = ((grid % period) < period / 2).astype(float)
    h = gamma.pdf(np.arange(0, 32, dt), 6) - gamma.pdf(np.arange(0, 32, dt), 16) / 6
    response = np.convolve(box, h)[:len(grid)] * dt
    return np.interp(times, grid, response)


# 1. No head motion: raw time courses, as the truth describes them.
still = os.path.join(work, "still")
simulate(still, "--motion-mm", "0", "--motion-deg", "0")
run = nibabel.load(os.path.join(still, "run.nii.gz"))
truth = nibabel.load(os.path.join(still, "truth", "activation.nii.gz")).get_fdata()
series = run.get_fdata().reshape(-1, run.shape[3])
times = np.arange(run.shape[3]) * run.header.get_zooms()[3]
design = np.column_stack([np.ones_like(times), times])
residual = np.eye(len(times)) - design @ np.linalg.pinv(design)
x = residual @ hrf_regressor(times, 40.0)
y = series @ residual.T
r = (y @ x) / (np.linalg.norm(y, axis=1) * np.linalg.norm(x) + 1e-12)
active = truth.ravel() >= 0.5
tissue = (series.mean(1) > 0.3 * series.mean(1).max()) & (truth.ravel() == 0)
check("truth voxels exist", active.sum() > 100, "(%d voxels)" % active.sum())
check("truth voxels follow the paradigm", np.mean(r[active]) > 0.3, "(mean r %.3f)" % np.mean(r[active]))
check("voxels outside the truth do not", np.median(np.abs(r[tissue])) < 0.12 and np.percentile(np.abs(r[tissue]), 99) < 0.4,
      "(median |r| %.3f, 99th percentile %.3f)" % (np.median(np.abs(r[tissue])), np.percentile(np.abs(r[tissue]), 99)))
check("grid is 64x64x22 at 3.75 mm, TR 2 s", run.shape == (64, 64, 22, 120) and np.allclose(run.header.get_zooms(), (3.75, 3.75, 3.75, 2.0)))

# 2. Default motion with dropped volumes.
moving = os.path.join(work, "moving")
simulate(moving, "--drop", "3", "--seed", "7")
volumes = nibabel.load(os.path.join(moving, "run.nii.gz")).shape[3]
rows = np.loadtxt(os.path.join(moving, "truth", "motion.tsv"), skiprows=1)
dropped = np.loadtxt(os.path.join(moving, "truth", "dropped.txt"), dtype=int).tolist()
check("dropped volumes are left out", volumes == 117 and len(dropped) == 3, "(%d volumes, dropped %s)" % (volumes, dropped))
check("motion.tsv has one row per volume", rows.shape == (volumes, 13))
check("volume 0 has identity motion", np.allclose(rows[0, 1:], [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]))
translation = np.linalg.norm(rows[:, [4, 8, 12]], axis=1)
check("there is head motion", translation.max() > 0.1, "(max %.2f mm at the matrix origin)" % translation.max())
with open(os.path.join(moving, "run.json")) as f:
    check("sidecar has RepetitionTime", '"RepetitionTime": 2.0' in f.read())
events = np.genfromtxt(os.path.join(moving, "events.tsv"), names=True, dtype=None, encoding=None)
task = events[events["trial_type"] == "task"]  # the rest blocks are listed too (the baseline)
check("events.tsv lists the task blocks", len(task) == 6 and task["onset"][1] == 40.0
      and np.all(events["trial_type"][1::2] == "rest"))

# 3. Same seed, same bytes.
again = os.path.join(work, "again")
simulate(again, "--drop", "3", "--seed", "7")
digest = lambda p: hashlib.sha256(open(p, "rb").read()).hexdigest()
check("same seed gives the same bytes", digest(os.path.join(moving, "run.nii.gz")) == digest(os.path.join(again, "run.nii.gz")))

subprocess.run(["rm", "-rf", work])
print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
