#!/usr/bin/python3
"""Activity detection: accuracy against speed, NeuroGlow's CCA variants and the GLM.

Simulated runs (`neuroglow simulate`, Colin27 + AAL precentral gyri, 120 volumes, TR 2 s,
period 40 s) at CNR 0.25, 0.5, 1, 2, without and with head motion (1.5 mm / 1.5 deg; the
moving runs are analysed as they are and realigned with the simulator's true motion, since
registration is not built yet), two seeds each. Per map: ROC AUC and the true-positive rate
at 1% and 5% false-positive rate against truth/activation.nii.gz (positives: active fraction
>= 0.5; negatives: brain voxels with none), from the final map (the last 80 s), scored by the
signed value (task activation positive). Timing: ms per incremental update (new volume in,
map out, no p-values) once the window is full, median over the run, as `neuroglow activity`
prints it. Also: AUC against window length, where detection fails (window shorter than a
period, dropped volumes, spikes, a wrong period), and the false-positive rate at p < 0.05 on
real resting data (nitime), which has no task.

Usage: run_benchmark.py [--quick]   (writes results.md, results.json and PNG charts here)
"""
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import nibabel  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
NEUROGLOW = os.environ.get("NEUROGLOW", os.path.join(ROOT, "build", "Logic", "CLI", "neuroglow"))
DATA = os.environ.get("NEUROGLOW_DATA", os.path.expanduser("~/.cache/neuroglow/data"))
QUICK = "--quick" in sys.argv
# NEUROGLOW_BENCH_WORK: a folder to keep the simulated runs in (and reuse on a rerun).
WORK = os.environ.get("NEUROGLOW_BENCH_WORK") or tempfile.mkdtemp(prefix="neuroglow-activity-bench-")
os.makedirs(WORK, exist_ok=True)

METHODS = {
    "CCA restricted (5 filters)": [],
    "CCA unrestricted (5 filters)": ["--unrestricted"],
    "CCA voxel alone": ["--no-spatial-filters"],
    "GLM": ["--method", "glm"],
}


def simulate(name, *extra, labels="Precentral_L,Precentral_R"):
    out = os.path.join(WORK, name)
    if not os.path.exists(os.path.join(out, "run.nii.gz")):
        subprocess.run([NEUROGLOW, "simulate", "--t1", os.path.join(DATA, "ch2.nii.gz"),
                        "--atlas", os.path.join(DATA, "aal.nii.gz"),
                        "--labels", labels, "--out", out, "--quiet"] + list(extra),
                       check=True, capture_output=True)
    return out


def analyse(run, flags, period=40.0, window=80.0, motion=None, pvalue=False):
    out = os.path.join(WORK, "map-%d.nii.gz" % time.monotonic_ns())
    command = [NEUROGLOW, "activity", run, "--period", str(period), "--window", str(window), "--out", out] + flags
    if motion:
        command += ["--motion", motion]
    p_out = out.replace("map-", "p-")
    if pvalue:
        command += ["--pvalue", p_out]
    printed = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    ms = float(re.search(r"update ([0-9.]+) ms median", printed).group(1))
    value = nibabel.load(out).get_fdata()
    p = nibabel.load(p_out).get_fdata() if pvalue else None
    return value, p, ms, printed.strip()


def roc(score, truth, brain):
    positive = truth >= 0.5
    negative = (truth == 0) & brain
    s_pos, s_neg = score[positive], score[negative]
    order = np.argsort(np.concatenate([s_pos, s_neg]), kind="mergesort")
    ranks = np.empty(len(order))
    ranks[order] = np.arange(1, len(order) + 1)
    auc = (ranks[:len(s_pos)].sum() - len(s_pos) * (len(s_pos) + 1) / 2) / (len(s_pos) * len(s_neg))
    tpr = {}
    for fpr in (0.01, 0.05):
        threshold = np.quantile(s_neg, 1 - fpr)
        tpr[fpr] = float(np.mean(s_pos > threshold))
    return float(auc), tpr[0.01], tpr[0.05]


def brain_of(run_dir):
    mean = nibabel.load(os.path.join(run_dir, "run.nii.gz")).get_fdata().mean(axis=3)
    return mean > 0.15 * np.percentile(mean, 98)


def machine():
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            model = re.search(r"model name\s*:\s*(.*)", f.read()).group(1)
    except (OSError, AttributeError):
        pass
    return "%s, %d cores, %s" % (model, os.cpu_count(), platform.platform())


results = {"machine": machine(), "neuroglow": NEUROGLOW, "detection": [], "windows": [], "failures": [], "null": []}
cnrs = [0.5, 1.0] if QUICK else [0.25, 0.5, 1.0, 2.0]
seeds = [1] if QUICK else [1, 2]
conditions = [("still", ["--motion-mm", "0", "--motion-deg", "0"], False),
              ("moving, uncorrected", [], False),
              ("moving, realigned (true motion)", [], True)]
for cnr in cnrs:
    for seed in seeds:
        for label, sim_flags, realign in conditions:
            run_dir = simulate("cnr%g-seed%d-%s" % (cnr, seed, "still" if sim_flags else "moving"),
                               "--cnr", str(cnr), "--seed", str(seed), *sim_flags)
            truth = nibabel.load(os.path.join(run_dir, "truth", "activation.nii.gz")).get_fdata()
            brain = brain_of(run_dir)
            for method, flags in METHODS.items():
                value, _, ms, printed = analyse(os.path.join(run_dir, "run.nii.gz"), flags,
                                                motion=os.path.join(run_dir, "truth", "motion.tsv") if realign else None)
                auc, tpr1, tpr5 = roc(value, truth, brain)
                row = dict(cnr=cnr, seed=seed, condition=label, method=method, auc=auc, tpr_at_fpr1=tpr1,
                           tpr_at_fpr5=tpr5, ms_per_update=ms, printed=printed)
                results["detection"].append(row)
                print("CNR %-4g seed %d %-32s %-30s AUC %.3f TPR@1%% %.2f TPR@5%% %.2f %7.1f ms" %
                      (cnr, seed, label, method, auc, tpr1, tpr5, ms), flush=True)

# AUC against window length (CNR 1, still).
run_dir = simulate("cnr1-seed1-still", "--cnr", "1", "--seed", "1", "--motion-mm", "0", "--motion-deg", "0")
truth = nibabel.load(os.path.join(run_dir, "truth", "activation.nii.gz")).get_fdata()
brain = brain_of(run_dir)
for window in ([40, 80] if QUICK else [30, 40, 80, 120, 160]):
    for method, flags in METHODS.items():
        value, _, ms, _ = analyse(os.path.join(run_dir, "run.nii.gz"), flags, window=window)
        auc, tpr1, tpr5 = roc(value, truth, brain)
        results["windows"].append(dict(window_s=window, method=method, auc=auc, tpr_at_fpr5=tpr5, ms_per_update=ms))
        print("window %4d s %-30s AUC %.3f %7.1f ms" % (window, method, auc, ms), flush=True)

# Where it breaks (CNR 1, still; restricted CCA and GLM).
cases = [("reference: 80 s window, right period", [], {}),
         ("window 30 s, shorter than one period", [], {"window": 30.0}),
         ("3 dropped volumes (times assumed index x TR)", ["--drop", "3"], {}),
         ("3 spikes", ["--spikes", "3"], {}),
         ("wrong period: analysed at 30 s", [], {"period": 30.0}),
         ("wrong period: analysed at 60 s", [], {"period": 60.0})]
for label, sim_flags, kwargs in cases:
    case_dir = simulate("break-" + re.sub(r"\W+", "-", label), "--cnr", "1", "--seed", "3",
                        "--motion-mm", "0", "--motion-deg", "0", *sim_flags)
    truth = nibabel.load(os.path.join(case_dir, "truth", "activation.nii.gz")).get_fdata()
    brain = brain_of(case_dir)
    for method in ("CCA restricted (5 filters)", "GLM"):
        value, _, ms, _ = analyse(os.path.join(case_dir, "run.nii.gz"), METHODS[method], **kwargs)
        auc, tpr1, tpr5 = roc(value, truth, brain)
        results["failures"].append(dict(case=label, method=method, auc=auc, tpr_at_fpr5=tpr5))
        print("%-48s %-28s AUC %.3f TPR@5%% %.2f" % (label, method, auc, tpr5), flush=True)

# Null data: real resting runs (no task); share of brain voxels with p < 0.05.
for name in ("fmri1.nii.gz", "fmri2.nii.gz"):
    path = os.path.join(DATA, name)
    frames = nibabel.load(path).shape[3]
    tr = 1.35
    for method in ("CCA restricted (5 filters)", "GLM"):
        value, p, _, printed = analyse(path, METHODS[method], period=40.0, window=frames * tr, pvalue=True)
        tested = p < 1.0
        fpr = float(np.mean(p[tested] < 0.05))
        results["null"].append(dict(run=name, method=method, voxels=int(tested.sum()), fpr_at_p05=fpr, printed=printed))
        print("null %s %-28s %d voxels, share p < 0.05: %.3f" % (name, method, tested.sum(), fpr), flush=True)
# Null data: a simulated run without labels.
null_dir = simulate("null", "--seed", "5", "--motion-mm", "0", "--motion-deg", "0", labels="")
for method in ("CCA restricted (5 filters)", "GLM"):
    value, p, _, printed = analyse(os.path.join(null_dir, "run.nii.gz"), METHODS[method], pvalue=True)
    tested = p < 1.0
    fpr = float(np.mean(p[tested] < 0.05))
    results["null"].append(dict(run="simulated null (no labels)", method=method, voxels=int(tested.sum()), fpr_at_p05=fpr, printed=printed))
    print("null simulated %-28s %d voxels, share p < 0.05: %.3f" % (method, tested.sum(), fpr), flush=True)

with open(os.path.join(HERE, "results.json"), "w") as f:
    json.dump(results, f, indent=1)

# Charts.
colors = dict(zip(METHODS, ["tab:red", "tab:orange", "tab:blue", "tab:green"]))
fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), sharey=True)
for ax, (label, _, _) in zip(axes, conditions):
    for method in METHODS:
        rows = [r for r in results["detection"] if r["method"] == method and r["condition"] == label]
        xs = sorted(set(r["cnr"] for r in rows))
        ys = [np.mean([r["auc"] for r in rows if r["cnr"] == c]) for c in xs]
        ax.plot(xs, ys, "o-", color=colors[method], label=method)
    ax.set_xscale("log", base=2)
    ax.set_title(label)
    ax.set_xlabel("CNR")
    ax.grid(alpha=0.3)
axes[0].set_ylabel("ROC AUC (mean over seeds)")
axes[0].legend(fontsize=8)
fig.suptitle("Activity detection against CNR (120 volumes, final 80 s window)")
fig.tight_layout()
fig.savefig(os.path.join(HERE, "auc_vs_cnr.png"), dpi=90)

fig, ax = plt.subplots(figsize=(7, 5))
for method in METHODS:
    rows = [r for r in results["windows"] if r["method"] == method]
    ax.plot([r["ms_per_update"] for r in rows], [r["auc"] for r in rows], "o-", color=colors[method], label=method)
    for r in rows:
        ax.annotate("%d s" % r["window_s"], (r["ms_per_update"], r["auc"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
ax.axvline(30, color="gray", ls="--", lw=1)
ax.text(30, ax.get_ylim()[0], " target 30 ms", color="gray", fontsize=8, va="bottom")
ax.set_xscale("log")
ax.set_xlabel("ms per incremental update (median, this machine)")
ax.set_ylabel("ROC AUC (CNR 1, no motion)")
ax.set_title("Accuracy against speed across window lengths")
ax.grid(alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(HERE, "auc_vs_ms.png"), dpi=90)

# Results file.
lines = ["# Activity detection benchmark", "",
         "Produced by `Testing/Benchmarks/activity/run_benchmark.py`%s on %s." % (" --quick" if QUICK else "", results["machine"]),
         "Every number below is what that run printed; rerun the script to reproduce.", "",
         "## Detection (ROC AUC; TPR at 1% / 5% FPR; ms per update), mean over seeds", "",
         "| CNR | condition | method | AUC | TPR@1% | TPR@5% | ms/update |", "|---|---|---|---|---|---|---|"]
for cnr in cnrs:
    for label, _, _ in conditions:
        for method in METHODS:
            rows = [r for r in results["detection"] if r["cnr"] == cnr and r["condition"] == label and r["method"] == method]
            lines.append("| %g | %s | %s | %.3f | %.2f | %.2f | %.1f |" % (
                cnr, label, method, np.mean([r["auc"] for r in rows]), np.mean([r["tpr_at_fpr1"] for r in rows]),
                np.mean([r["tpr_at_fpr5"] for r in rows]), np.median([r["ms_per_update"] for r in rows])))
lines += ["", "## Window length (CNR 1, no motion)", "", "| window | method | AUC | TPR@5% | ms/update |", "|---|---|---|---|---|"]
for r in results["windows"]:
    lines.append("| %d s | %s | %.3f | %.2f | %.1f |" % (r["window_s"], r["method"], r["auc"], r["tpr_at_fpr5"], r["ms_per_update"]))
lines += ["", "## Where it breaks (CNR 1, no motion, seed 3)", "", "| case | method | AUC | TPR@5% |", "|---|---|---|---|"]
for r in results["failures"]:
    lines.append("| %s | %s | %.3f | %.2f |" % (r["case"], r["method"], r["auc"], r["tpr_at_fpr5"]))
lines += ["", "## Null data: share of tested voxels with p < 0.05 (nominal 0.05)", "", "| run | method | voxels | share |", "|---|---|---|---|"]
for r in results["null"]:
    lines.append("| %s | %s | %d | %.3f |" % (r["run"], r["method"], r["voxels"], r["fpr_at_p05"]))
lines += ["", "Charts: `auc_vs_cnr.png` (AUC against CNR per method and condition), `auc_vs_ms.png` (AUC against ms per update across window lengths)."]
with open(os.path.join(HERE, "results.md"), "w") as f:
    f.write("\n".join(lines) + "\n")
if not os.environ.get("NEUROGLOW_BENCH_WORK"):
    subprocess.run(["rm", "-rf", WORK])
print("wrote", os.path.join(HERE, "results.md"))
