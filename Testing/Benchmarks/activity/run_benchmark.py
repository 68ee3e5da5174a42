#!/usr/bin/python3
"""Activity detection: accuracy against speed, NeuroGlow's CCA variants and the GLM.

Detection. Simulated runs (`neuroglow simulate`, Colin27 + AAL precentral gyri, 64x64x22 at
3.75 mm, 120 volumes, TR 2 s) of two designs: blocks (period 40 s, task first, analysed with
`--period 40`) and event-related (2 s events of two conditions, 6-12 s apart, a BIDS
events.tsv given to both `simulate --events` and `activity --events`, as
Logic/Activity/Testing/event_related_detection.py does). Each at several CNR levels (blocks:
the plateau, events: the response's peak, over the noise sigma) and seeds, in these
conditions:
  still                                   no head motion
  moving, uncorrected                     1.5 mm / 1.5 deg peak motion, analysed as it is
  moving, realigned (own estimates)       `neuroglow motion-correct RUN --out DIR`, then
                                          `activity --motion DIR/motion.tsv`
  moving, realigned + motion regressors   the same, and `--nuisance motion`
  moving, realigned (true motion)         reference, blocks and the live window only: the
                                          simulator's truth/motion.tsv (the previous runs' only
                                          realignment)
Every method (restricted CCA with the five spatial filters, the default; unrestricted CCA;
CCA on the voxel alone; GLM), and two windows: the live one (`--window 80`, the map after the
last volume: the last 80 s) and the whole run (`--whole-run`). Per map: ROC AUC and the
true-positive rate at 1% and 5% false-positive rate against truth/activation.nii.gz
(positives: every voxel with active fraction >= 0.5; negatives: brain voxels - the run's mean
above 15% of its 98th percentile - with none), scored by the signed value (task activation
positive).

Speed. Milliseconds per incremental update (new volume in, map out, no p-values) once the
window is full (from volume 40 on), median over the run, at 64x64x22 (the CNR 1 still block
run) and at the whole brain, 72x86x60 at 2.5 mm (`simulate --matrix 72,86,60 --voxel 2.5`,
60 volumes, TR 2 s): every method, the bound-first live mode (`--exact-from 0.9`), and on a
moving run realigned with its own estimates the restricted CCA and the GLM without and with
`--nuisance motion`; repeated, interleaved, medians. The live window's figure is the one
`neuroglow activity` prints ("update X ms median"); the whole run's (measured once) is the
median of `--timings` over the same volumes. The speed section runs last, alone (the
simulations that run in the background during the detection are finished by then); the
machine is shared, so `uptime`'s load average is recorded before and after it.

Also: AUC against window length, where detection fails (window shorter than a period, dropped
volumes, spikes, a wrong period), and the share of voxels with p < 0.05 on null data (the
real nitime resting runs, a simulated null run); AUCs compared with the results.json found
next to this script before the run, where the run and the analysis are the same.

Usage: run_benchmark.py [--quick] [--out DIR]
  (writes results.md, results.json, auc_vs_cnr.png, auc_vs_ms.png to DIR, default here;
   NEUROGLOW_BENCH_WORK=DIR keeps the simulated runs there and reuses them)
"""
import concurrent.futures
import hashlib
import json
import os
import platform
import re
import shutil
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
OUT = sys.argv[sys.argv.index("--out") + 1] if "--out" in sys.argv else HERE
os.makedirs(OUT, exist_ok=True)
# NEUROGLOW_BENCH_WORK: a folder to keep the simulated runs in (and reuse on a rerun).
WORK = os.environ.get("NEUROGLOW_BENCH_WORK") or tempfile.mkdtemp(prefix="neuroglow-activity-bench-")
os.makedirs(WORK, exist_ok=True)
STARTED = time.monotonic()


def binary_snapshot(path):
    """A copy of the binary for the whole run (the build folder may be rebuilt meanwhile), and
    what it was: sha256, modification time, the source tree's commit and its modified files."""
    copy = os.path.join(WORK, "neuroglow")
    shutil.copy2(path, copy)
    with open(copy, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()
    git = lambda *a: subprocess.run(["git", "-C", ROOT] + list(a), capture_output=True, text=True).stdout.rstrip()
    modified = [line[3:] for line in git("status", "--porcelain", "--untracked-files=no").splitlines()]
    return copy, dict(path=path, sha256=digest, modified_at=time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(
        os.path.getmtime(path))), commit=git("rev-parse", "--short", "HEAD"),
        sources_modified=[m for m in modified if m.endswith((".cxx", ".h", ".txt", ".glsl"))])


NEUROGLOW, BINARY = binary_snapshot(NEUROGLOW)

RESTRICTED, LIVE_MODE, GLM = "CCA restricted (5 filters)", "CCA restricted, bound-first (exact from 0.9)", "GLM"
METHODS = {
    RESTRICTED: [],
    "CCA unrestricted (5 filters)": ["--unrestricted"],
    "CCA voxel alone": ["--no-spatial-filters"],
    GLM: ["--method", "glm"],
}
WINDOWS = {"live (80 s)": ["--window", "80"], "whole run": ["--whole-run"]}
LIVE, WHOLE = list(WINDOWS)
STILL = ["--motion-mm", "0", "--motion-deg", "0"]
VOLUMES, TR, STEADY_FROM = 120, 2.0, 40  # 40 volumes = the 80 s window
# (label, moving run?, realignment: None / "own" / "true", nuisance motion?, designs, windows)
CONDITIONS = [
    ("still", False, None, False, None, None),
    ("moving, uncorrected", True, None, False, None, None),
    ("moving, realigned (own estimates)", True, "own", False, None, None),
    ("moving, realigned + motion regressors", True, "own", True, None, None),
    ("moving, realigned (true motion)", True, "true", False, ["block"], [LIVE]),
]
MAIN_CONDITIONS = [c[0] for c in CONDITIONS[:4]]
DESIGNS = ["block", "event-related"]
CNRS = [1.0] if QUICK else [0.5, 1.0, 2.0]
SEEDS = {1.0: [1]} if QUICK else {0.5: [1], 1.0: [1, 2], 2.0: [1]}
BRAIN_SIM = ["--matrix", "72,86,60", "--voxel", "2.5", "--volumes", "60"]
REPEATS = 1 if QUICK else 3

PREVIOUS = None
if os.path.exists(os.path.join(HERE, "results.json")):
    with open(os.path.join(HERE, "results.json")) as f:
        PREVIOUS = json.load(f)


def load():
    return "%.2f %.2f %.2f" % os.getloadavg()


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def say(text):
    print(text, flush=True)


# Preparation (simulate, decompress, realign) runs one at a time on a background thread, in
# the order it is asked for, while the analyses run; every analysis waits for its run.
PREPARER = concurrent.futures.ThreadPoolExecutor(max_workers=1)
PREPARED = {}


def events_file(path, seed):
    """The event-related design of event_related_detection.py, over this run's length."""
    rng = np.random.default_rng(10 + seed)
    with open(path, "w") as f:
        f.write("onset\tduration\ttrial_type\n")
        t, n = 4.0, 0
        while t < VOLUMES * TR - 12:
            f.write("%.2f\t2\t%s\n" % (t, "finger" if n % 2 == 0 else "foot"))
            f.write("%.2f\t%.2f\trest\n" % (t + 2, 4.0))
            t += rng.uniform(6.0, 12.0)
            n += 1
    return n


def _prepare(name, extra, labels, realign):
    out = os.path.join(WORK, name)
    run = os.path.join(out, "run.nii")
    if not os.path.exists(run):
        subprocess.run([NEUROGLOW, "simulate", "--t1", os.path.join(DATA, "ch2.nii.gz"),
                        "--atlas", os.path.join(DATA, "aal.nii.gz"),
                        "--labels", labels, "--out", out, "--quiet"] + list(extra),
                       check=True, capture_output=True)
        # Uncompressed, the run loads faster in every analysis (same data).
        subprocess.run(["gunzip", "-f", os.path.join(out, "run.nii.gz")], check=True)
    if realign and not os.path.exists(os.path.join(out, "mc", "motion.tsv")):
        subprocess.run([NEUROGLOW, "motion-correct", run, "--out", os.path.join(out, "mc")],
                       check=True, capture_output=True)
    return out


def prepare(name, *extra, labels="Precentral_L,Precentral_R", realign=False):
    """Queues a run (idempotent); returns a future of its folder."""
    if name not in PREPARED:
        PREPARED[name] = PREPARER.submit(_prepare, name, extra, labels, realign)
    return PREPARED[name]


def design_of(design, seed):
    """Simulator and analysis flags of a design."""
    if design == "block":
        return [], ["--period", "40"]
    path = os.path.join(WORK, "events-seed%d.tsv" % seed)
    if not os.path.exists(path):  # written once: a queued simulation may be reading it
        events_file(path, seed)
    return ["--events", path], ["--events", path]


def run_name(design, cnr, seed, moving):
    return "%s-cnr%g-seed%d-%s" % (design, cnr, seed, "moving" if moving else "still")


def queue_run(design, cnr, seed, moving):
    sim_design, _ = design_of(design, seed)
    return prepare(run_name(design, cnr, seed, moving), "--cnr", str(cnr), "--seed", str(seed),
                   "--volumes", str(VOLUMES), "--tr", str(TR), *sim_design, *([] if moving else STILL),
                   realign=moving)


def analyse(run, flags, design=("--period", "40"), window=("--window", "80"), motion=None, pvalue=False):
    out = os.path.join(WORK, "map-%d.nii" % time.monotonic_ns())
    timings = out.replace(".nii", ".json")
    command = [NEUROGLOW, "activity", run, *design, *window, "--out", out, "--timings", timings] + list(flags)
    if motion:
        command += ["--motion", motion]
    p_out = out.replace("map-", "p-")
    if pvalue:
        command += ["--pvalue", p_out]
    printed = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    ms = float(re.search(r"update ([0-9.]+) ms median", printed).group(1))
    with open(timings) as f:
        per_update = json.load(f)["ms_per_update"]
    steady = float(np.median(per_update[STEADY_FROM:])) if len(per_update) > STEADY_FROM else None
    value = np.asarray(nibabel.load(out).dataobj, dtype=float)
    p = np.asarray(nibabel.load(p_out).dataobj, dtype=float) if pvalue else None
    for path in (out, timings) + ((p_out,) if pvalue else ()):
        os.remove(path)
    return value, p, ms, steady, printed.strip()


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


def truth_and_brain(run_dir):
    truth = np.asarray(nibabel.load(os.path.join(run_dir, "truth", "activation.nii.gz")).dataobj, dtype=float)
    mean = np.asarray(nibabel.load(os.path.join(run_dir, "run.nii")).dataobj, dtype=float).mean(axis=3)
    return truth, mean > 0.15 * np.percentile(mean, 98)


def shown_differently(live, exact, threshold=0.9):
    """Voxels the display (|value| >= threshold) would show otherwise than from the exact map."""
    shown = np.abs(exact) >= threshold
    return int(np.sum(shown != (np.abs(live) >= threshold)) + np.sum(shown & (live != exact)))


def expected_response(design, seed):
    """The design's task response per volume: its boxcar (every non-rest event, weight 1)
    convolved with SPM's canonical HRF (gamma 6 minus gamma 16 over 6), at 0.1 s."""
    from scipy.stats import gamma
    dt = 0.1
    t = np.arange(0.0, VOLUMES * TR, dt)
    if design == "block":
        box = ((t % 40.0) < 20.0).astype(float)
    else:
        box = np.zeros_like(t)
        with open(design_of(design, seed)[1][1]) as f:
            for line in f.read().splitlines()[1:]:
                onset, duration, kind = line.split("\t")
                if kind != "rest":
                    box[(t >= float(onset)) & (t < float(onset) + float(duration))] = 1.0
    h = np.arange(0.0, 32.0, dt)
    h = gamma.pdf(h, 6) - gamma.pdf(h, 16) / 6
    return (np.convolve(box, h)[:len(t)] * dt)[::int(round(TR / dt))][:VOLUMES]


def task_motion_r2(response, motion_tsv, volumes):
    """Share of the response's variance (after constant and linear drift) that the 6 realignment
    parameters (3 translations, 3 small-angle rotations from motion.tsv) explain over the
    last `volumes` volumes."""
    m = np.loadtxt(motion_tsv, skiprows=1)[:, 1:].reshape(-1, 3, 4)
    x = np.column_stack([m[:, 0, 3], m[:, 1, 3], m[:, 2, 3], m[:, 2, 1], m[:, 0, 2], m[:, 1, 0]])[-volumes:]
    y = response[-volumes:]
    drift = np.column_stack([np.ones(len(y)), np.arange(len(y))])
    residual = lambda a: a - drift @ np.linalg.lstsq(drift, a, rcond=None)[0]
    y, x = residual(y), residual(x)
    fit = x @ np.linalg.lstsq(x, y, rcond=None)[0]
    return float(1.0 - np.sum((y - fit) ** 2) / np.sum(y ** 2))


def machine():
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            model = re.search(r"model name\s*:\s*(.*)", f.read()).group(1)
    except (OSError, AttributeError):
        pass
    return "%s, %d cores, %s" % (model, os.cpu_count(), platform.platform())


def mean_of(rows, key):
    return float(np.mean([r[key] for r in rows]))


results = {"machine": machine(), "neuroglow": BINARY, "quick": QUICK, "uptime_at_start": uptime(),
           "cnrs": CNRS, "seeds": {str(k): v for k, v in SEEDS.items()}, "detection": [], "windows": [],
           "failures": [], "null": [], "collinearity": [], "speed": [], "speed_whole_run": [], "brain": []}
say("start: " + results["uptime_at_start"])

# Queue every simulation now, in the order the analyses need them; the speed section's
# whole-brain runs last.
for cnr in CNRS:
    for seed in SEEDS[cnr]:
        for design in DESIGNS:
            for moving in (False, True):
                queue_run(design, cnr, seed, moving)
BREAK_CASES = [("reference: 80 s window, right period", [], {}),
               ("window 30 s, shorter than one period", [], {"window": ("--window", "30")}),
               ("3 dropped volumes (times assumed index x TR)", ["--drop", "3"], {}),
               ("3 spikes", ["--spikes", "3"], {}),
               ("wrong period: analysed at 30 s", [], {"design": ("--period", "30")}),
               ("wrong period: analysed at 60 s", [], {"design": ("--period", "60")})]
for label, sim_flags, _ in BREAK_CASES:
    prepare("break-" + re.sub(r"\W+", "-", label), "--cnr", "1", "--seed", "3", *STILL, *sim_flags)
prepare("null", "--seed", "5", *STILL, labels="")
prepare("brain-cnr1-seed1-still", "--cnr", "1", "--seed", "1", *STILL, *BRAIN_SIM)
prepare("brain-cnr1-seed1-moving", "--cnr", "1", "--seed", "1", *BRAIN_SIM, realign=True)

# Detection.
for cnr in CNRS:
    for seed in SEEDS[cnr]:
        for design in DESIGNS:
            _, analysis_design = design_of(design, seed)
            for label, moving, realign, nuisance, designs, windows in CONDITIONS:
                if designs and design not in designs:
                    continue
                run_dir = queue_run(design, cnr, seed, moving).result()
                truth, brain = truth_and_brain(run_dir)
                motion = {None: None, "own": os.path.join(run_dir, "mc", "motion.tsv"),
                          "true": os.path.join(run_dir, "truth", "motion.tsv")}[realign]
                for window, window_flags in WINDOWS.items():
                    if windows and window not in windows:
                        continue
                    for method, flags in METHODS.items():
                        value, _, ms, steady, printed = analyse(
                            os.path.join(run_dir, "run.nii"), flags + (["--nuisance", "motion"] if nuisance else []),
                            design=analysis_design, window=window_flags, motion=motion)
                        auc, tpr1, tpr5 = roc(value, truth, brain)
                        results["detection"].append(dict(
                            design=design, cnr=cnr, seed=seed, condition=label, window=window, method=method, auc=auc,
                            tpr_at_fpr1=tpr1, tpr_at_fpr5=tpr5, ms_printed=ms, ms_steady=steady, printed=printed))
                        say("%-13s CNR %-3g seed %d %-37s %-11s %-28s AUC %.3f TPR@1%% %.2f TPR@5%% %.2f" % (
                            design, cnr, seed, label, window, method, auc, tpr1, tpr5))

# How much of the task response the realignment parameters themselves explain (own estimates),
# in the last 80 s (the live window) and over the whole run: what --nuisance motion takes away.
for cnr in CNRS:
    for seed in SEEDS[cnr]:
        for design in DESIGNS:
            run_dir = queue_run(design, cnr, seed, True).result()
            row = dict(design=design, cnr=cnr, seed=seed)
            for window, volumes in ((LIVE, STEADY_FROM), (WHOLE, VOLUMES)):
                row[window] = task_motion_r2(expected_response(design, seed), os.path.join(run_dir, "mc", "motion.tsv"),
                                             volumes)
            results["collinearity"].append(row)
            say("task response explained by the 6 realignment parameters: %-13s CNR %-3g seed %d  "
                "last 80 s R2 %.2f, whole run R2 %.2f" % (design, cnr, seed, row[LIVE], row[WHOLE]))

# AUC against window length (block, CNR 1, still, seed 1).
run_dir = queue_run("block", 1.0, 1, False).result()
truth, brain = truth_and_brain(run_dir)
for window in ([40, 80] if QUICK else [30, 40, 80, 120, 160]):
    for method, flags in METHODS.items():
        value, _, ms, _, _ = analyse(os.path.join(run_dir, "run.nii"), flags, window=("--window", str(window)))
        auc, tpr1, tpr5 = roc(value, truth, brain)
        results["windows"].append(dict(window_s=window, method=method, auc=auc, tpr_at_fpr1=tpr1, tpr_at_fpr5=tpr5,
                                       ms_per_update=ms))
        say("window %4d s %-30s AUC %.3f TPR@1%% %.2f TPR@5%% %.2f" % (window, method, auc, tpr1, tpr5))

# Where it breaks (block, CNR 1, still, seed 3; restricted CCA and GLM, live window).
for label, sim_flags, kwargs in BREAK_CASES:
    case_dir = PREPARED["break-" + re.sub(r"\W+", "-", label)].result()
    truth, brain = truth_and_brain(case_dir)
    for method in (RESTRICTED, GLM):
        value, _, _, _, _ = analyse(os.path.join(case_dir, "run.nii"), METHODS[method], **kwargs)
        auc, tpr1, tpr5 = roc(value, truth, brain)
        results["failures"].append(dict(case=label, method=method, auc=auc, tpr_at_fpr1=tpr1, tpr_at_fpr5=tpr5))
        say("%-48s %-28s AUC %.3f TPR@1%% %.2f TPR@5%% %.2f" % (label, method, auc, tpr1, tpr5))

# Null data: real resting runs (no task) and a simulated run without labels; share of tested
# voxels with p < 0.05 (the calibration benchmark measures this properly; kept for continuity).
null_runs = [(name, os.path.join(DATA, name)) for name in ("fmri1.nii.gz", "fmri2.nii.gz")]
null_runs.append(("simulated null (no labels)", os.path.join(PREPARED["null"].result(), "run.nii")))
for name, path in null_runs:
    if not os.path.exists(path):
        say("null %s: not found, skipped" % path)
        continue
    real = name.startswith("fmri")
    window = ("--window", str(nibabel.load(path).shape[3] * 1.35)) if real else ("--window", "80")
    for method in (RESTRICTED, GLM):
        _, p, _, _, printed = analyse(path, METHODS[method], window=window, pvalue=True)
        tested = p < 1.0
        fpr = float(np.mean(p[tested] < 0.05))
        results["null"].append(dict(run=name, method=method, voxels=int(tested.sum()), fpr_at_p05=fpr, printed=printed))
        say("null %-28s %-28s %d voxels, share p < 0.05: %.3f" % (name, method, tested.sum(), fpr))

# Speed, alone: every preparation is done first.
for future in PREPARED.values():
    future.result()
PREPARER.shutdown()
results["uptime_before_speed"] = uptime()
say("speed, before: " + results["uptime_before_speed"])
SPEED = dict(METHODS)
SPEED[LIVE_MODE] = ["--exact-from", "0.9"]
SPEED_MOVING = {RESTRICTED + ", realigned": ([], False), RESTRICTED + ", realigned + motion regressors": ([], True),
                GLM + ", realigned": (METHODS[GLM], False), GLM + ", realigned + motion regressors": (METHODS[GLM], True)}
SIZES = [("64x64x22 (3.75 mm)", queue_run("block", 1.0, 1, False).result(), queue_run("block", 1.0, 1, True).result()),
         ("72x86x60 (2.5 mm)", PREPARED["brain-cnr1-seed1-still"].result(), PREPARED["brain-cnr1-seed1-moving"].result())]
for size, still_dir, moving_dir in SIZES:
    truth, brain = truth_and_brain(still_dir)
    configs = [(m, still_dir, f, None) for m, f in SPEED.items()]
    configs += [(m, moving_dir, f + (["--nuisance", "motion"] if n else []), os.path.join(moving_dir, "mc", "motion.tsv"))
                for m, (f, n) in SPEED_MOVING.items()]
    runs = {m: [] for m, _, _, _ in configs}
    maps, printed_first, loads = {}, {}, {m: [] for m, _, _, _ in configs}
    for repeat in range(REPEATS):
        for method, run_dir, flags, motion in configs:
            loads[method].append(load())
            value, _, ms, _, printed = analyse(os.path.join(run_dir, "run.nii"), flags, motion=motion)
            runs[method].append(ms)
            if repeat == 0:
                maps[method], printed_first[method] = value, printed
    for method, run_dir, flags, motion in configs:
        row = dict(size=size, method=method, run="still" if run_dir == still_dir else "moving, realigned (own estimates)",
                   ms_per_update=float(np.median(runs[method])), ms_runs=runs[method], load=loads[method],
                   printed=printed_first[method])
        if run_dir == still_dir and method != LIVE_MODE:
            row["auc"], row["tpr_at_fpr1"], _ = roc(maps[method], truth, brain)
        if method == LIVE_MODE:
            row["shown_differently"] = shown_differently(maps[LIVE_MODE], maps[RESTRICTED])
        results["speed"].append(row)
        say("speed %-19s %-58s %8.1f ms (runs %s)%s" % (
            size, method, row["ms_per_update"], " ".join("%.1f" % x for x in runs[method]),
            "  AUC %.3f TPR@1%% %.2f" % (row["auc"], row["tpr_at_fpr1"]) if "auc" in row else
            "  shown differently at |rho| >= 0.9: %d voxels" % row.get("shown_differently", 0) if method == LIVE_MODE else ""))
    for method, flags in METHODS.items():
        value, _, _, steady, printed = analyse(os.path.join(still_dir, "run.nii"), flags, window=("--whole-run",))
        auc, tpr1, _ = roc(value, truth, brain)
        results["speed_whole_run"].append(dict(size=size, method=method, ms_per_update=steady, auc=auc, tpr_at_fpr1=tpr1,
                                               load=load(), printed=printed))
        say("speed %-19s %-58s %8.1f ms (whole run, once)  AUC %.3f TPR@1%% %.2f" % (size, method, steady, auc, tpr1))
results["uptime_after_speed"] = uptime()
say("speed, after: " + results["uptime_after_speed"])

# Against the results.json that was here before the run: same design (blocks), run (CNR, seed,
# motion), condition, live window and method.
comparison = []
if PREVIOUS:
    for r in results["detection"]:
        if r["design"] != "block" or r["window"] != LIVE:
            continue
        before = [p for p in PREVIOUS.get("detection", []) if p.get("design", "block") == "block"
                  and p.get("window", LIVE) == LIVE and p["cnr"] == r["cnr"] and p["seed"] == r["seed"]
                  and p["condition"] == r["condition"] and p["method"] == r["method"]]
        if before:
            comparison.append(dict(cnr=r["cnr"], seed=r["seed"], condition=r["condition"], method=r["method"],
                                   auc_before=before[0]["auc"], auc_now=r["auc"],
                                   tpr1_before=before[0]["tpr_at_fpr1"], tpr1_now=r["tpr_at_fpr1"],
                                   ms_before=before[0].get("ms_per_update", before[0].get("ms_printed"))))
results["comparison"] = comparison
results["runtime_s"] = time.monotonic() - STARTED
results["uptime_at_end"] = uptime()
with open(os.path.join(OUT, "results.json"), "w") as f:
    json.dump(results, f, indent=1)


def rows_of(design, condition, window, method, cnr=None):
    return [r for r in results["detection"] if r["design"] == design and r["condition"] == condition
            and r["window"] == window and r["method"] == method and (cnr is None or r["cnr"] == cnr)]


# Charts.
colors = dict(zip(list(METHODS) + [LIVE_MODE], ["tab:red", "tab:orange", "tab:blue", "tab:green", "tab:purple"]))
fig, axes = plt.subplots(len(DESIGNS), len(MAIN_CONDITIONS), figsize=(17, 8), sharey=True, squeeze=False)
for i, design in enumerate(DESIGNS):
    for j, condition in enumerate(MAIN_CONDITIONS):
        ax = axes[i][j]
        for method in METHODS:
            for window, style in zip(WINDOWS, ["o-", "s--"]):
                xs = [c for c in CNRS if rows_of(design, condition, window, method, c)]
                ys = [mean_of(rows_of(design, condition, window, method, c), "auc") for c in xs]
                ax.plot(xs, ys, style, color=colors[method], label="%s, %s" % (method, window), ms=4)
        if len(CNRS) > 1:
            ax.set_xscale("log", base=2)
        ax.set_title("%s: %s" % (design, condition), fontsize=9)
        ax.set_xlabel("CNR")
        ax.grid(alpha=0.3)
    axes[i][0].set_ylabel("ROC AUC (mean over seeds)")
handles, labels = axes[0][0].get_legend_handles_labels()
fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8)
fig.suptitle("Activity detection against CNR (64x64x22, 120 volumes; solid: live 80 s window, dashed: whole run)")
fig.tight_layout(rect=(0, 0.08, 1, 0.96))
fig.savefig(os.path.join(OUT, "auc_vs_cnr.png"), dpi=80)

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(14, 5.5))
for method in METHODS:
    rows = [r for r in results["windows"] if r["method"] == method]
    ax1.plot([r["ms_per_update"] for r in rows], [r["auc"] for r in rows], "o-", color=colors[method], label=method)
    for r in rows:
        ax1.annotate("%d s" % r["window_s"], (r["ms_per_update"], r["auc"]), fontsize=7, xytext=(3, 3),
                     textcoords="offset points")
ax1.set_xscale("log")
ax1.set_xlabel("ms per incremental update (median, this machine, one run each)")
ax1.set_ylabel("ROC AUC (block, CNR 1, no motion, seed 1)")
ax1.set_title("Across window lengths (64x64x22)")
ax1.grid(alpha=0.3)
ax1.legend(fontsize=7)
for size, marker in zip([s[0] for s in SIZES], ["o", "s"]):
    rows = {r["method"]: r for r in results["speed"] if r["size"] == size and r["run"] == "still"}
    for method, r in rows.items():
        auc = rows[RESTRICTED]["auc"] if method == LIVE_MODE else r["auc"]
        ax2.plot(r["ms_per_update"], auc, "*" if method == LIVE_MODE else marker, color=colors[method],
                 ms=13 if method == LIVE_MODE else 8, label="%s, %s" % (method, size))
ax2.axvline(30, color="gray", ls="--", lw=1)
ax2.text(30, 0.02, " target 30 ms (64x64x22)", color="gray", fontsize=7, rotation=90, va="bottom",
         transform=ax2.get_xaxis_transform())
ax2.set_xscale("log")
ax2.set_xlabel("ms per update, live 80 s window (median of %d runs, this shared machine)" % REPEATS)
ax2.set_ylabel("ROC AUC (block, CNR 1, no motion, seed 1; live window)")
ax2.set_title("Both sizes: circles 64x64x22, squares 72x86x60 at 2.5 mm\n"
              "(the star, bound-first, is drawn at the exact map's AUC: it shows the same voxels)", fontsize=9)
ax2.grid(alpha=0.3)
ax2.legend(fontsize=6, loc="lower right")
fig.tight_layout()
fig.savefig(os.path.join(OUT, "auc_vs_ms.png"), dpi=80)

# Results file.
seeds_text = ", ".join("CNR %g: seed%s %s" % (c, "s" if len(SEEDS[c]) > 1 else "", ", ".join(map(str, SEEDS[c])))
                       for c in CNRS)
lines = ["# Activity detection benchmark", "",
         "Produced by `Testing/Benchmarks/activity/run_benchmark.py`%s on %s." % (
             " --quick" if QUICK else "", results["machine"]),
         "Binary: `%s` (sha256 %s, built %s), a copy taken at the start; source tree at %s%s." % (
             BINARY["path"], BINARY["sha256"][:12], BINARY["modified_at"], BINARY["commit"],
             " with uncommitted changes to %s" % ", ".join("`%s`" % m for m in BINARY["sources_modified"])
             if BINARY["sources_modified"] else ""),
         "Every number below is what that run printed; rerun the script to reproduce. Runtime %.1f min." % (
             results["runtime_s"] / 60), "",
         "Load (`uptime`): at the start `%s`; before the speed section `%s`; after it `%s`. The machine is shared: "
         "the ms figures are under whatever else ran on its 2 cores." % (
             results["uptime_at_start"], results["uptime_before_speed"], results["uptime_after_speed"]), "",
         "## Detection (64x64x22, 120 volumes, TR 2 s; ROC AUC, TPR at 1% / 5% FPR), mean over seeds", "",
         "Runs: %s. Positives: truth/activation >= 0.5; negatives: brain voxels with activation 0." % seeds_text, ""]
for design in DESIGNS:
    lines += ["### %s" % design, "", "| CNR | condition | method | live AUC | live TPR@1%% | live TPR@5%% | whole-run AUC | "
              "whole-run TPR@1%% | whole-run TPR@5%% |".replace("%%", "%"), "|---|---|---|---|---|---|---|---|---|"]
    for cnr in CNRS:
        for condition in [c[0] for c in CONDITIONS]:
            for method in METHODS:
                live, whole = rows_of(design, condition, LIVE, method, cnr), rows_of(design, condition, WHOLE, method, cnr)
                if not live and not whole:
                    continue
                cells = []
                for rows in (live, whole):
                    cells += ["%.3f" % mean_of(rows, "auc"), "%.2f" % mean_of(rows, "tpr_at_fpr1"),
                              "%.2f" % mean_of(rows, "tpr_at_fpr5")] if rows else ["-", "-", "-"]
                lines.append("| %g | %s | %s | %s |" % (cnr, condition, method, " | ".join(cells)))
    lines.append("")

lines += ["### Task response against the realignment parameters (own estimates, moving runs)", "",
          "Share of the expected response's variance (HRF-convolved design, after constant and linear drift) that "
          "the 6 realignment parameters explain: what `--nuisance motion` removes from the task's side.", "",
          "| design | CNR | seed | last 80 s (live window) R2 | whole run R2 |", "|---|---|---|---|---|"]
for r in results["collinearity"]:
    lines.append("| %s | %g | %d | %.2f | %.2f |" % (r["design"], r["cnr"], r["seed"], r[LIVE], r[WHOLE]))
lines += ["", "## Speed: ms per update once the window is full (new volume in, map out)", "",
          "Live 80 s window: median over %d interleaved runs of what `neuroglow activity` printed (its median over "
          "the run's updates from volume 40 on). Block design, CNR 1; the still run unless said; the moving run "
          "realigned with `motion-correct`'s estimates (the resampling is outside the timed update). 64x64x22: "
          "120 volumes; 72x86x60 at 2.5 mm: 60 volumes. The AUC is the still run's live map." % REPEATS, "",
          "| size | method | run | ms/update | runs (ms) | load (1 min) | AUC | TPR@1% |", "|---|---|---|---|---|---|---|---|"]
for r in results["speed"]:
    lines.append("| %s | %s | %s | %.1f | %s | %s | %s | %s |" % (
        r["size"], r["method"], r["run"], r["ms_per_update"], " ".join("%.1f" % x for x in r["ms_runs"]),
        " ".join(x.split()[0] for x in r["load"]), "%.3f" % r["auc"] if "auc" in r else "-",
        "%.2f" % r["tpr_at_fpr1"] if "auc" in r else "-"))
for r in results["speed"]:
    if "shown_differently" in r:
        lines.append("")
        lines.append("Bound-first (%s): voxels shown at |rho| >= 0.9 otherwise than from the exact map: %d." % (
            r["size"], r["shown_differently"]))
lines += ["", "Whole run (`--whole-run`, the still run, once): median of `--timings` from volume 40 on.", "",
          "| size | method | ms/update | AUC | TPR@1% |", "|---|---|---|---|---|"]
for r in results["speed_whole_run"]:
    lines.append("| %s | %s | %.1f | %.3f | %.2f |" % (r["size"], r["method"], r["ms_per_update"], r["auc"], r["tpr_at_fpr1"]))

if comparison:
    lines += ["", "## Against the results.json committed before this run (blocks, live window, same run and method)", "",
              "| CNR | condition | method | AUC before | AUC now | TPR@1% before | TPR@1% now |", "|---|---|---|---|---|---|---|"]
    keys = []
    for c in comparison:
        key = (c["cnr"], c["condition"], c["method"])
        if key not in keys:
            keys.append(key)
    for key in keys:
        rows = [c for c in comparison if (c["cnr"], c["condition"], c["method"]) == key]
        lines.append("| %g | %s | %s | %.3f | %.3f | %.2f | %.2f |" % (
            key[0], key[1], key[2], mean_of(rows, "auc_before"), mean_of(rows, "auc_now"),
            mean_of(rows, "tpr1_before"), mean_of(rows, "tpr1_now")))
    lines += ["", "Mean over the seeds present in both (%s). Largest AUC change of one map: %.3f." % (
        seeds_text, max(abs(c["auc_now"] - c["auc_before"]) for c in comparison))]

lines += ["", "## Window length (block, CNR 1, no motion, seed 1; one run each)", "",
          "| window | method | AUC | TPR@1% | TPR@5% | ms/update |", "|---|---|---|---|---|---|"]
for r in results["windows"]:
    lines.append("| %d s | %s | %.3f | %.2f | %.2f | %.1f |" % (r["window_s"], r["method"], r["auc"], r["tpr_at_fpr1"],
                                                             r["tpr_at_fpr5"], r["ms_per_update"]))
lines += ["", "## Where it breaks (block, CNR 1, no motion, seed 3, live window)", "",
          "| case | method | AUC | TPR@1% | TPR@5% |", "|---|---|---|---|---|"]
for r in results["failures"]:
    lines.append("| %s | %s | %.3f | %.2f | %.2f |" % (r["case"], r["method"], r["auc"], r["tpr_at_fpr1"], r["tpr_at_fpr5"]))
lines += ["", "## Null data: share of tested voxels with p < 0.05 (nominal 0.05)", "",
          "| run | method | voxels | share |", "|---|---|---|---|"]
for r in results["null"]:
    lines.append("| %s | %s | %d | %.3f |" % (r["run"], r["method"], r["voxels"], r["fpr_at_p05"]))
lines += ["", "Charts: `auc_vs_cnr.png` (AUC against CNR per design, condition, method and window), `auc_vs_ms.png` "
          "(AUC against ms per update across window lengths, and at both sizes)."]
with open(os.path.join(OUT, "results.md"), "w") as f:
    f.write("\n".join(lines) + "\n")
if not os.environ.get("NEUROGLOW_BENCH_WORK"):
    subprocess.run(["rm", "-rf", WORK])
say("runtime %.1f min; end: %s" % (results["runtime_s"] / 60, results["uptime_at_end"]))
say("wrote " + os.path.join(OUT, "results.md"))
