#!/usr/bin/python3
"""`neuroglow session --headless` on a replay of a simulated motor run at 10x speed, checked
with nibabel and numpy only: every volume recorded bit for bit, one timings line per volume,
the final activity map finds the simulated activation (AUC against the truth), the motion
estimates follow the simulated head, events.tsv is the simulator's paradigm, and the
exports are there for conventional tools.
Usage: session_cli_test.py NEUROGLOW DATA_DIR
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

import nibabel
import numpy as np

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-session-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def auc(values, truth, brain):
    pos, neg = values[(truth > 0) & brain], values[(truth == 0) & brain]
    return float(np.mean(pos[:, None] > neg[None, ::7]))


sim = os.path.join(work, "sim")
volumes = 60
subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data,
                "--labels", "Precentral_L,Precentral_R", "--out", sim, "--volumes", str(volumes), "--cnr", "2",
                "--quiet"], check=True)
run = nibabel.load(os.path.join(sim, "run.nii.gz"))
frames = np.asarray(run.dataobj)
out = os.path.join(work, "session")
printed = subprocess.run([neuroglow, "session", "--headless", "--source",
                          "replay:%s?speed=10" % os.path.join(sim, "run.nii.gz"),
                          "--t1", "%s/ch2.nii.gz" % data, "--period", "40", "--out", out],
                         capture_output=True, text=True)
if printed.returncode != 0:
    print(printed.stderr)
    raise SystemExit("session failed")
summary = json.loads(printed.stdout)
check("every volume received, recorded and processed",
      summary["received"] == volumes and summary["recorded"] == volumes and summary["processed"] == volumes,
      "(%d/%d/%d)" % (summary["received"], summary["recorded"], summary["processed"]))
recorded_ok = all(np.array_equal(np.asarray(nibabel.load(os.path.join(out, "recording", "vol_%06d.nii" % t)).dataobj),
                                 frames[..., t]) for t in range(volumes))
check("the recording holds every volume bit for bit", recorded_ok)
timings = [json.loads(l) for l in open(os.path.join(out, "timings.jsonl"))]
check("one timings line per volume, processed after it arrived", len(timings) == volumes and
      all(t["processed_s"] >= t["arrival_s"] for t in timings))
# At 10x (a volume every 0.2 s) the map and its glow take longer than a TR here: the session
# falls behind, keeps motion-correcting every volume, maps only the newest, and says so.
skipped = sum(1 for t in timings if t.get("catching_up"))
check("falling behind at 10x, it catches up on the newest volume and says so",
      summary["maps"] >= 1 and skipped == summary["maps_skipped_catching_up"] > 0 and
      "catching up" in printed.stderr, "(%d maps, %d volumes without a map)" % (summary["maps"], skipped))

truth = nibabel.load(os.path.join(sim, "truth", "activation.nii.gz")).get_fdata()
mean = frames.mean(axis=3)
brain = mean > 0.15 * np.percentile(mean, 98)
activity = nibabel.load(os.path.join(out, "activity.nii.gz"))
score = auc(activity.get_fdata(), truth, brain)
check("the final activity map finds the simulated activation", score > 0.85, "(AUC %.3f)" % score)
check("the map is on the fMRI grid", np.allclose(activity.affine, run.affine, atol=1e-3) and
      activity.shape == run.shape[:3])
p = nibabel.load(os.path.join(out, "pvalue.nii.gz")).get_fdata()
check("p-values lie in [0, 1]", p.min() >= 0 and p.max() <= 1)

rows = [l.split() for l in open(os.path.join(out, "motion.tsv")).read().strip().splitlines()[1:]]
truth_rows = [l.split() for l in open(os.path.join(sim, "truth", "motion.tsv")).read().strip().splitlines()[1:]]
translation = max(np.linalg.norm(np.array([float(r[4]), float(r[8]), float(r[12])]) -
                                 np.array([float(t[4]), float(t[8]), float(t[12])])) for r, t in zip(rows, truth_rows))
check("motion.tsv follows the simulated head", len(rows) == volumes and translation < 1.0,
      "(worst translation error %.2f mm)" % translation)
check("motion.par and fd.tsv have a row per volume",
      len(open(os.path.join(out, "motion.par")).read().split("\n")) - 1 == volumes and
      len(open(os.path.join(out, "fd.tsv")).read().strip().split("\n")) - 1 == volumes)
ours = list(csv.DictReader(open(os.path.join(out, "events.tsv")), delimiter="\t"))
theirs = list(csv.DictReader(open(os.path.join(sim, "events.tsv")), delimiter="\t"))
task = lambda rows: [(float(r["onset"]), float(r["duration"])) for r in rows if r["trial_type"] == "task"]
check("events.tsv has the simulator's task blocks", task(ours) == task(theirs) and task(ours),
      "(%d blocks)" % len(task(ours)))
xfm = np.loadtxt(os.path.join(out, "fmri_to_t1.txt"))
true_xfm = np.loadtxt(os.path.join(sim, "truth", "fmri_to_t1.txt"))
check("the co-registration is close to the simulated fMRI->T1", np.abs(xfm[:3, 3] - true_xfm[:3, 3]).max() < 2.0,
      "(%.2f mm)" % np.abs(xfm[:3, 3] - true_xfm[:3, 3]).max())

shutil.rmtree(work)
print("%d of %d checks passed" % (sum(results), len(results)))
sys.exit(0 if all(results) else 1)
