#!/usr/bin/python3
"""Registration benchmark: NeuroGlow's motion correction and co-registration side by side with
elastix and MRtrix3's mrregister, in the same run, on simulated runs with ground truth (the
foundation simulator on the real Colin27 T1) and on the real nitime run.

Error of a motion estimate: Jenkinson's RMS deviation over a sphere of 50 mm about the EPI
grid's centre (as FSL's rmsdiff computes it) against truth/motion.tsv. Times: NeuroGlow's
per-volume registration time as its CLI measures it in-process (the run is read once);
elastix's own "Total time elapsed" (it reads the two small images itself) and mrregister's
process wall time (it has no in-process timer), so the peers carry a few ms of I/O and
process start that NeuroGlow does not.

Usage: run_benchmark.py [--neuroglow PATH] [--data DIR] [--quick]
Writes results.json, results.md and the PNG charts next to this script, and prints what it
measured (printed.log is that output).
"""
import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time

import nibabel
import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.abspath(os.path.join(here, "..", "..", ".."))
parser = argparse.ArgumentParser()
parser.add_argument("--neuroglow", default=os.path.join(root, "build", "Logic", "CLI", "neuroglow"))
parser.add_argument("--data", default=os.environ.get("NEUROGLOW_DATA", os.path.expanduser("~/.cache/neuroglow/data")))
parser.add_argument("--quick", action="store_true", help="fewer runs (a smoke test of the script)")
args = parser.parse_args()
ng, data = args.neuroglow, args.data
work = tempfile.mkdtemp(prefix="neuroglow-regbench-")
t1 = os.path.join(data, "ch2.nii.gz")
atlas = os.path.join(data, "aal.nii.gz")
rng = np.random.default_rng(2026)


def say(*a):
    print(*a, flush=True)


def machine():
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    versions = {
        "elastix": subprocess.run(["elastix", "--version"], capture_output=True, text=True).stdout.strip(),
        "mrregister": subprocess.run(["mrregister", "-version"], capture_output=True, text=True).stdout.splitlines()[0],
    }
    return {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform(), "peers": versions,
            "load_at_start": open("/proc/loadavg").read().split()[:3]}


# ---------------------------------------------------------------- transforms (RAS mm, 4x4)
def rigid(tx, ty, tz, rx, ry, rz, centre):
    """x' = R (x - c) + c + t, R = Rz Ry Rx (radians), as NeuroGlow's RigidMatrix."""
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    r = (np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
         @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]]))
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = centre - r @ centre + np.array([tx, ty, tz])
    return m


def rms_deviation(a, b, centre, radius=50.0):
    m = a @ np.linalg.inv(b) - np.eye(4)
    A, t = m[:3, :3], m[:3, :3] @ centre + m[:3, 3]
    return float(np.sqrt(radius ** 2 / 5.0 * np.trace(A.T @ A) + t @ t))


def read_motion_tsv(path):
    out = []
    for line in open(path).read().strip().splitlines()[1:]:
        m = np.eye(4)
        m[:3, :] = np.array([float(x) for x in line.split()[1:13]]).reshape(3, 4)
        out.append(m)
    return out


def grid_centre(img):
    return (img.affine @ np.append((np.array(img.shape[:3]) - 1) / 2.0, 1.0))[:3]


# ---------------------------------------------------------------- the tools
LPS = np.diag([-1.0, -1.0, 1.0, 1.0])


def elastix(fixed, moving, params, out):
    """The fixed->moving world transform elastix finds (RAS), and its own time in s."""
    os.makedirs(out, exist_ok=True)
    start = time.perf_counter()
    p = subprocess.run(["elastix", "-f", fixed, "-m", moving, "-p", params, "-out", out, "-threads", "2"],
                       capture_output=True, text=True)
    wall = time.perf_counter() - start
    text = open(os.path.join(out, "TransformParameters.0.txt")).read() if p.returncode == 0 else ""
    if not text:
        return None, wall
    par = [float(x) for x in re.search(r"\(TransformParameters ([^)]*)\)", text).group(1).split()]
    c = np.array([float(x) for x in re.search(r"\(CenterOfRotationPoint ([^)]*)\)", text).group(1).split()])
    lps = rigid(par[3], par[4], par[5], par[0], par[1], par[2], c) # ComputeZYX: R = Rz Ry Rx
    log = open(os.path.join(out, "elastix.log")).read()
    own = re.findall(r"Total time elapsed: ([0-9.]+)s", log)
    return LPS @ lps @ LPS, float(own[-1]) if own else wall


def mrregister(fixed, moving, out):
    """mrregister MOVING FIXED -type rigid: its matrix maps fixed (template) points to moving
    points in scanner (RAS) coordinates; wall time in s."""
    start = time.perf_counter()
    p = subprocess.run(["mrregister", moving, fixed, "-type", "rigid", "-rigid", out, "-nthreads", "2", "-force",
                        "-quiet"], capture_output=True, text=True)
    wall = time.perf_counter() - start
    if p.returncode != 0:
        return None, wall
    return np.loadtxt(out, comments="#"), wall


def neuroglow_motion(run_path, out, settings):
    rep = json.loads(subprocess.run([ng, "motion-correct", run_path, "--out", out] + settings, check=True,
                                    capture_output=True, text=True).stdout)
    return read_motion_tsv(os.path.join(out, "motion.tsv")), rep


def simulate(out, *extra):
    subprocess.run([ng, "simulate", "--t1", t1, "--atlas", atlas, "--out", out, "--quiet"] + list(extra),
                   check=True, capture_output=True)
    return out


def save_volume(img, t, path):
    nibabel.save(nibabel.Nifti1Image(np.asarray(img.dataobj[..., t], dtype=np.float32), img.affine), path)


results = {"machine": machine(), "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
say("machine:", json.dumps(results["machine"]))

# ---------------------------------------------------------------- 1. motion: speed vs error
# Two grids: the 64x64x22 slab at 3.75 mm (TR 2 s) and a whole-brain 73x88x73 grid at 2.5 mm
# (TR 1 s). Every setting and both peers run on the same simulated runs, one after another.
settings = {
    "NeuroGlow default (fast: 6000 points, 2 levels)": [],
    "NeuroGlow ITK reference (2 levels, 10% sampled)": ["--method", "itk"],
    "NeuroGlow fast, 2000 points": ["--points", "2000"],
    "NeuroGlow fast, 1 level": ["--levels", "1"],
    "NeuroGlow fast, correlation": ["--metric", "cc"],
    "NeuroGlow ITK, correlation": ["--method", "itk", "--metric", "cc"],
}
# The whole-brain grid: 20 volumes and four settings (ITK takes ~0.3-2 s a volume there,
# the peers 3-7 s a pair), so that the whole script stays under an hour on a loaded machine.
grids = {
    "slab 64x64x22, 3.75 mm": {"extra": [], "peer_every": 6 if args.quick else 3, "volumes": 30,
                               "settings": list(settings)},
    "whole brain 73x88x73, 2.5 mm": {"extra": ["--matrix", "73,88,73", "--voxel", "2.5", "--tr", "1"],
                                     "peer_every": 6 if args.quick else 5, "volumes": 20,
                                     "settings": list(settings)[:3] + ["NeuroGlow fast, correlation"]},
}
seeds = [1] if args.quick else [1, 2, 3]
motions = [0.5, 1.5, 3.0]
peers = ["elastix (rigid, MS, 2 levels)", "mrregister -type rigid"]
results["motion"] = {}
for grid, g in grids.items():
    motion = {name: {"errors": [], "ms": []} for name in g["settings"] + peers}
    peer_every = g["peer_every"]
    volumes = 12 if args.quick else g["volumes"]
    for seed in seeds:
        for m in motions:
            sim = simulate(os.path.join(work, "mot_%s_s%d_m%g" % (grid.split()[0], seed, m)), "--volumes", str(volumes),
                           "--seed", str(seed), "--motion-mm", str(m), "--motion-deg", str(m),
                           "--labels", "Precentral_L,Precentral_R", *g["extra"])
            run_path = os.path.join(sim, "run.nii.gz")
            truth = read_motion_tsv(os.path.join(sim, "truth", "motion.tsv"))
            img = nibabel.load(run_path)
            centre = grid_centre(img)
            line = []
            for name in g["settings"]:
                flags = settings[name]
                est, rep = neuroglow_motion(run_path, os.path.join(sim, "mc"), flags)
                errs = [rms_deviation(a, b, centre) for a, b in zip(est[1:], truth[1:])]
                motion[name]["errors"] += errs
                motion[name]["ms"] += rep["ms"][1:]
                line.append("%s %.3f mm %.1f ms" % (name.split(" (")[0].replace("NeuroGlow ", ""), np.median(errs),
                                                     np.median(rep["ms"][1:])))
            ref = os.path.join(sim, "v0.nii")
            save_volume(img, 0, ref)
            pe, pm = [], []
            for t in range(peer_every, volumes, peer_every):
                vol = os.path.join(sim, "v%d.nii" % t)
                save_volume(img, t, vol)
                e, secs = elastix(ref, vol, os.path.join(here, "elastix_rigid_motion.txt"), os.path.join(sim, "el%d" % t))
                r, wall = mrregister(ref, vol, os.path.join(sim, "mr%d.txt" % t))
                for name, mat, sec in ((peers[0], e, secs), (peers[1], r, wall)):
                    err = rms_deviation(mat, truth[t], centre) if mat is not None else float("inf")
                    motion[name]["errors"].append(err)
                    motion[name]["ms"].append(1000.0 * sec)
                    (pe if name == peers[0] else pm).append(err)
            say("motion %s seed %d, %.1f mm/deg (load %s): " % (grid, seed, m, open("/proc/loadavg").read().split()[0]) +
                "; ".join(line) + "; elastix %.3f mm, mrregister %.3f mm" % (np.median(pe), np.median(pm)))
    summary = {}
    for name, v in motion.items():
        e, ms = np.array(v["errors"]), np.array(v["ms"])
        summary[name] = {"pairs": len(e), "median_error_mm": float(np.median(e)), "p95_error_mm": float(np.percentile(e, 95)),
                         "max_error_mm": float(e.max()), "median_ms": float(np.median(ms)),
                         "p95_ms": float(np.percentile(ms, 95))}
        say("  %-50s %4d pairs  error median %.3f p95 %.3f mm   time median %.1f p95 %.1f ms" % (
            name, len(e), summary[name]["median_error_mm"], summary[name]["p95_error_mm"], summary[name]["median_ms"],
            summary[name]["p95_ms"]))
    d, i = summary["NeuroGlow default (fast: 6000 points, 2 levels)"], summary["NeuroGlow ITK reference (2 levels, 10% sampled)"]
    say("  %s: default against the ITK reference: %.1fx faster, error %.2fx; against elastix %.1fx faster, "
        "against mrregister %.1fx faster" % (grid, i["median_ms"] / d["median_ms"], d["median_error_mm"] / i["median_error_mm"],
                                              summary[peers[0]]["median_ms"] / d["median_ms"],
                                              summary[peers[1]]["median_ms"] / d["median_ms"]))
    results["motion"][grid] = summary

# ---------------------------------------------------------------- 2. capture range
magnitudes = [0, 2, 5, 8, 11, 14, 17, 20]
trials = 2 if args.quick else 4
capture = {"NeuroGlow": {}, "NeuroGlow ITK": {}, "elastix": {}, "mrregister": {}}
base = simulate(os.path.join(work, "cap_ref"), "--volumes", "2", "--seed", "40", "--motion-mm", "0", "--motion-deg", "0")
ref_img = nibabel.load(os.path.join(base, "run.nii.gz"))
ref_path = os.path.join(base, "v0.nii")
save_volume(ref_img, 0, ref_path)
for mag in magnitudes:
    for tool in capture:
        capture[tool][mag] = []
    for trial in range(trials):
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        signs = rng.choice([-1.0, 1.0], size=3)
        offset = list(mag * direction) + list(signs * mag / np.sqrt(3.0))
        sim = simulate(os.path.join(work, "cap_%d_%d" % (mag, trial)), "--volumes", "2", "--seed", "40", "--motion-mm", "0",
                       "--motion-deg", "0", "--fmri-offset", ",".join("%.4f" % x for x in offset))
        img = nibabel.load(os.path.join(sim, "run.nii.gz"))
        centre = grid_centre(img)
        # The moved head: tissue at reference point x appears at fmri_to_t1^-1 x.
        truth = np.linalg.inv(np.loadtxt(os.path.join(sim, "truth", "fmri_to_t1.txt")))
        vol = os.path.join(sim, "v0.nii")
        save_volume(img, 0, vol)
        pair = os.path.join(sim, "pair.nii.gz")
        both = np.stack([np.asarray(ref_img.dataobj[..., 0]), np.asarray(img.dataobj[..., 0])], axis=-1).astype(np.float32)
        nibabel.save(nibabel.Nifti1Image(both, ref_img.affine), pair)
        est, _ = neuroglow_motion(pair, os.path.join(sim, "mc"), ["--fd-threshold", "1000"])
        est_itk, _ = neuroglow_motion(pair, os.path.join(sim, "mci"), ["--fd-threshold", "1000", "--method", "itk"])
        e, _ = elastix(ref_path, vol, os.path.join(here, "elastix_rigid_motion.txt"), os.path.join(sim, "el"))
        r, _ = mrregister(ref_path, vol, os.path.join(sim, "mr.txt"))
        for tool, mat in (("NeuroGlow", est[1]), ("NeuroGlow ITK", est_itk[1]), ("elastix", e), ("mrregister", r)):
            capture[tool][mag].append(rms_deviation(mat, truth, centre) if mat is not None else float("inf"))
    say("capture %2d mm/deg: " % mag + ", ".join("%s %d/%d" % (t, sum(x < 0.5 for x in capture[t][mag]), trials)
                                                 for t in capture))
results["capture"] = {t: {str(m): {"success": sum(x < 0.5 for x in v), "trials": len(v), "errors_mm": v}
                          for m, v in c.items()} for t, c in capture.items()}

# ---------------------------------------------------------------- 3. co-registration to the real T1
offsets = [0, 3, 6, 9, 12, 15]
co_trials = 2 if args.quick else 3
coreg = {"NeuroGlow (rigid MI)": {}, "elastix (rigid MI, 3 levels)": {}, "mrregister -type rigid": {}}
for mag in offsets:
    for tool in coreg:
        coreg[tool][mag] = {"errors": [], "s": []}
    for trial in range(co_trials):
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        signs = rng.choice([-1.0, 1.0], size=3)
        offset = list(mag * direction) + list(signs * mag / np.sqrt(3.0))
        sim = simulate(os.path.join(work, "co_%d_%d" % (mag, trial)), "--volumes", "2", "--seed", str(60 + trial),
                       "--motion-mm", "0", "--motion-deg", "0", "--fmri-offset", ",".join("%.4f" % x for x in offset))
        run_path = os.path.join(sim, "run.nii.gz")
        img = nibabel.load(run_path)
        centre = grid_centre(img)
        truth = np.loadtxt(os.path.join(sim, "truth", "fmri_to_t1.txt"))
        epi = os.path.join(sim, "epi.nii")
        save_volume(img, 0, epi)
        xfm = os.path.join(sim, "xfm.txt")
        start = time.perf_counter()
        rep = json.loads(subprocess.run([ng, "coregister", "--moving", run_path + ",0", "--fixed", t1, "--out", xfm],
                                        check=True, capture_output=True, text=True).stdout)
        ours = np.loadtxt(xfm)
        e, secs = elastix(epi, t1, os.path.join(here, "elastix_rigid_mi.txt"), os.path.join(sim, "el"))
        r, wall = mrregister(epi, t1, os.path.join(sim, "mr.txt"))
        for tool, mat, s in (("NeuroGlow (rigid MI)", ours, rep["ms"] / 1000.0),
                             ("elastix (rigid MI, 3 levels)", e, secs), ("mrregister -type rigid", r, wall)):
            coreg[tool][mag]["errors"].append(rms_deviation(mat, truth, centre) if mat is not None else float("inf"))
            coreg[tool][mag]["s"].append(s)
    say("coreg %2d mm/deg: " % mag + ", ".join("%s %.2f mm %.2f s" % (t.split(" ")[0], np.median(coreg[t][mag]["errors"]),
                                                                       np.median(coreg[t][mag]["s"])) for t in coreg))
results["coregistration"] = {t: {str(m): v for m, v in c.items()} for t, c in coreg.items()}

# ---------------------------------------------------------------- 4. the real nitime run
real = os.path.join(data, "fmri1.nii.gz")
real_img = nibabel.load(real)
centre = grid_centre(real_img)
ours, rep = neuroglow_motion(real, os.path.join(work, "real_mc"), [])
rdir = os.path.join(work, "real")
os.makedirs(rdir, exist_ok=True)
save_volume(real_img, 0, os.path.join(rdir, "v0.nii"))
real_rows = []
for t in range(real_img.shape[3]):
    vol = os.path.join(rdir, "v%d.nii" % t)
    save_volume(real_img, t, vol)
    e, _ = elastix(os.path.join(rdir, "v0.nii"), vol, os.path.join(here, "elastix_rigid_motion.txt"), os.path.join(rdir, "el%d" % t))
    r, _ = mrregister(os.path.join(rdir, "v0.nii"), vol, os.path.join(rdir, "mr%d.txt" % t))
    real_rows.append({
        "volume": t,
        "neuroglow_vs_elastix_mm": rms_deviation(ours[t], e, centre) if e is not None else None,
        "neuroglow_vs_mrregister_mm": rms_deviation(ours[t], r, centre) if r is not None else None,
        "elastix_vs_mrregister_mm": rms_deviation(e, r, centre) if e is not None and r is not None else None,
        "neuroglow_from_identity_mm": rms_deviation(ours[t], np.eye(4), centre),
        "elastix_from_identity_mm": rms_deviation(e, np.eye(4), centre) if e is not None else None,
        "neuroglow_flags": None,
    })
flags = open(os.path.join(work, "real_mc", "quality.tsv")).read().strip().splitlines()[1:]
for row, line in zip(real_rows, flags):
    row["neuroglow_flags"] = line.split("\t")[-1]
results["real_run"] = {"file": "nitime fmri1.nii.gz (%s, %d volumes)" % ("x".join(map(str, real_img.shape[:3])), real_img.shape[3]),
                       "rows": real_rows}
col = lambda k: np.array([r[k] for r in real_rows if r[k] is not None])
say("real run: NeuroGlow vs elastix median %.2f mm (max %.2f), vs mrregister %.2f mm, elastix vs mrregister %.2f mm; "
    "NeuroGlow flagged %d of %d volumes" % (np.median(col("neuroglow_vs_elastix_mm")), col("neuroglow_vs_elastix_mm").max(),
                                            np.median(col("neuroglow_vs_mrregister_mm")), np.median(col("elastix_vs_mrregister_mm")),
                                            sum(r["neuroglow_flags"] != "ok" for r in real_rows), len(real_rows)))

results["machine"]["load_at_end"] = open("/proc/loadavg").read().split()[:3]
with open(os.path.join(here, "results.json"), "w") as f:
    json.dump(results, f, indent=1)

# ---------------------------------------------------------------- charts
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

fig, axes = plt.subplots(1, 2, figsize=(13, 5))
for ax, (grid, summary) in zip(axes, results["motion"].items()):
    for name, s in summary.items():
        marker = "o" if name.startswith("NeuroGlow") else "s"
        ax.errorbar(s["median_ms"], s["median_error_mm"], yerr=[[0], [s["p95_error_mm"] - s["median_error_mm"]]],
                    fmt=marker, capsize=3, label=name)
    ax.axhline(0.1, color="grey", ls=":", lw=1)
    ax.axvline(25 if grid.startswith("slab") else 60, color="grey", ls=":", lw=1)
    ax.set_xscale("log")
    ax.set_xlabel("time per volume, ms (log; median)")
    ax.set_ylabel("RMS error vs truth, mm (median, bar to p95)")
    ax.set_title("%s (targets dotted)" % grid)
    ax.legend(fontsize=7)
fig.suptitle("Motion correction: time against error, same run")
fig.tight_layout()
fig.savefig(os.path.join(here, "motion_time_vs_error.png"), dpi=110)

fig, ax = plt.subplots(figsize=(7, 4))
for tool, c in capture.items():
    ax.plot(magnitudes, [sum(x < 0.5 for x in c[m]) / len(c[m]) for m in magnitudes], "o-", label=tool)
ax.set_xlabel("applied motion, mm and degrees")
ax.set_ylabel("success rate (error < 0.5 mm)")
ax.set_title("Capture range of the motion registration (from the identity)")
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(here, "capture_range.png"), dpi=110)

fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
for tool, c in coreg.items():
    a1.plot(offsets, [np.median(c[m]["errors"]) for m in offsets], "o-", label=tool)
    a2.plot(offsets, [np.median(c[m]["s"]) for m in offsets], "o-", label=tool)
a1.set_yscale("log")
a1.axhline(1.0, color="grey", ls=":", lw=1)
a1.set_xlabel("applied fMRI->T1 offset, mm and degrees")
a1.set_ylabel("RMS error vs truth, mm (median, log)")
a2.set_xlabel("applied fMRI->T1 offset, mm and degrees")
a2.set_ylabel("time, s (median)")
a1.legend(fontsize=7)
fig.suptitle("Co-registration of a simulated EPI to the real Colin27 T1")
fig.tight_layout()
fig.savefig(os.path.join(here, "coregistration.png"), dpi=110)
say("wrote results.json and charts to", here)
shutil.rmtree(work, ignore_errors=True)
