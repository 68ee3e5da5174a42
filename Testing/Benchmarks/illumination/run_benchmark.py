#!/usr/bin/python3
"""Illumination: local ambient occlusion, time against error, on the real Colin27 T1.

AL: the fast sheared-ray method (`neuroglow lao`, full 181x217x181 volume, T1 preset,
R = 16 mm, a = 0.4 mm, S = 31) at K = 16, 32, 64, 128 (one slice per step) and at K = 32
with 0.5 mm steps, and the brute-force reference at K = 16 and 32, against the reference at
K = 256 (the truth). The reference is far too slow for the whole volume at K = 256, so the
reference runs compute every 12th axial slice (16 slices, 628k voxels); errors are over
those slices, and the reference's full-volume time is projected from its time per voxel
(marked as projected). Errors: mean and max |AL - truth| over all voxels of the slices,
and over the visible ones (tau > 0: what the renderer shows).

AE: a simulated activation of the left precentral gyrus (`neuroglow simulate`, a few
hundred active EPI voxels, its true fMRI->T1 matrix), through the emission preset: the
sparse update (only what the emission can reach) against the full-grid sweep, and the
error of the sparse result against the reference AE at K = 32 on the same slices.

Pictures: an axial slice of AL and of AE, so a reader can see the shadows and the glow.

Usage: run_benchmark.py   (writes results.md, results.json, printed.log's content on
stdout, and PNG charts here)
"""
import json
import os
import platform
import subprocess
import sys
import tempfile

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import nibabel  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
NEUROGLOW = os.environ.get("NEUROGLOW", os.path.join(ROOT, "build", "Logic", "CLI", "neuroglow"))
DATA = os.environ.get("NEUROGLOW_DATA", os.path.expanduser("~/.cache/neuroglow/data"))
WORK = os.environ.get("NEUROGLOW_BENCH_WORK") or tempfile.mkdtemp(prefix="neuroglow-lao-bench-")
os.makedirs(WORK, exist_ok=True)
T1 = os.path.join(DATA, "ch2.nii.gz")
SLICE_STEP = 12
TARGET_S = 2.0
REPEATS = 5  # runs of the timed settings the targets are about (this VM's timings vary by ~20%)


def lao(name, *args):
    out = os.path.join(WORK, name + ".nii.gz")
    cmd = [NEUROGLOW, "lao", "--volume", T1, "--out", out] + [str(a) for a in args]
    done = subprocess.run(cmd, check=True, capture_output=True, text=True)
    report = json.loads(done.stdout.strip().splitlines()[-1])
    print(f"  {name}: {' '.join(str(a) for a in args)} -> {done.stdout.strip()}", flush=True)
    return out, report


def load(path):
    """The voxels as (x, y, z) or (x, y, z, components); NIfTI keeps vectors in dimension 5."""
    a = np.asarray(nibabel.load(path).dataobj, dtype=np.float64)
    return a.reshape(a.shape[:3] + (a.shape[4],)) if a.ndim == 5 else a


def errors(value, truth, visible):
    rows = truth.shape[2]
    keep = np.zeros(truth.shape, bool)
    keep[:, :, 0:rows:SLICE_STEP] = True
    d = np.abs(value - truth)
    return {"mae": float(d[keep].mean()), "max": float(d[keep].max()),
            "mae_visible": float(d[keep & visible].mean()), "max_visible": float(d[keep & visible].max())}


def main():
    machine = f"{platform.node()}: {os.cpu_count()} cores, " + next(
        (l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"machine: {machine}", flush=True)
    t1 = nibabel.load(T1)
    voxels = int(np.prod(t1.shape))
    computed = int(np.prod(t1.shape[:2])) * len(range(0, t1.shape[2], SLICE_STEP))
    results = {"machine": machine, "volume": list(t1.shape), "slice_step": SLICE_STEP,
               "reference_voxels": computed, "al": [], "ae": {}}

    print("AL truth: reference, K = 256", flush=True)
    cached = os.path.join(WORK, "truth.json")
    if os.path.exists(cached):  # a kept NEUROGLOW_BENCH_WORK: the truth does not change
        truth_path, truth_report = os.path.join(WORK, "truth.nii.gz"), json.load(open(cached))
    else:
        truth_path, truth_report = lao("truth", "--method", "reference", "--rays", 256, "--slice-step", SLICE_STEP)
        json.dump(truth_report, open(cached, "w"))
    truth = load(truth_path)
    # Visible voxels: non-zero extinction (the T1 preset is clear below 45).
    data = np.asarray(t1.dataobj, dtype=np.float64)
    visible = data > 45.0
    results["truth_s_slices"] = truth_report["al_s"]

    runs = [("reference", 16, 0.0), ("reference", 32, 0.0), ("fast", 16, 0.0), ("fast", 32, 0.0),
            ("fast", 64, 0.0), ("fast", 128, 0.0), ("fast", 32, 0.5)]
    for method, rays, step in runs:
        args = ["--method", method, "--rays", rays]
        if method == "reference":
            args += ["--slice-step", SLICE_STEP]
        else:
            args += ["--sweep-step-mm", step]
        name = f"al_{method}_{rays}_{step}"
        path, report = lao(name, *args)
        e = errors(load(path), truth, visible)
        seconds = report["al_s"]
        repeats = []
        if method == "fast" and rays == 32 and not step:  # the target's setting: how much it varies here
            repeats = [seconds] + [lao(name, *args)[1]["al_s"] for _ in range(REPEATS - 1)]
            seconds = float(np.median(repeats))
        projected = method == "reference"
        if projected:
            seconds = seconds * voxels / computed
        results["al"].append({"method": method, "rays": rays, "sweep_step_mm": step, "seconds": seconds,
                              "repeats": repeats, "projected": projected, **e})

    print("AE: simulated left precentral activation", flush=True)
    run = os.path.join(WORK, "run")
    if not os.path.exists(os.path.join(run, "truth", "activation.nii.gz")):
        subprocess.run([NEUROGLOW, "simulate", "--t1", T1, "--atlas", os.path.join(DATA, "aal.nii.gz"),
                        "--labels", "Precentral_L", "--volumes", "4", "--out", run, "--quiet"],
                       check=True, capture_output=True)
    activation = os.path.join(run, "truth", "activation.nii.gz")
    xfm = os.path.join(run, "truth", "fmri_to_t1.txt")
    # The next TR's map: the same activation, each active voxel changed by up to 10%.
    image = nibabel.load(activation)
    first = np.asarray(image.dataobj, dtype=np.float32)
    rng = np.random.default_rng(1)

    def save(name, values):
        path = os.path.join(WORK, name)
        nibabel.save(nibabel.Nifti1Image(values.astype(np.float32), image.affine), path)
        return path

    def perturbed(values):
        return values * (1.0 + 0.1 * rng.uniform(-1, 1, values.shape)) * (values > 0)

    # A smaller activation too: the 150 most active voxels of the same region.
    small = np.where(first >= np.sort(first.ravel())[-150], first, 0.0)
    results["ae"] = []
    for label, values in (("left precentral gyrus", first), ("its core (the ~150 most active voxels, ties kept)", small)):
        tag = "small" if values is small else "large"
        now, following = save(f"activation_{tag}.nii.gz", values), save(f"activation_{tag}_next.nii.gz", perturbed(values))
        active = int((values > 0.3).sum())  # the emission preset glows above 0.3
        ae_args = ["--activity", now, "--update-activity", following, "--xfm", xfm]
        _, ref = lao(f"al_ref32_{tag}", "--method", "reference", "--rays", 32, "--slice-step", SLICE_STEP, *ae_args,
                     "--out-ae", os.path.join(WORK, f"ae_ref_{tag}.nii.gz"))
        ae_ref = load(os.path.join(WORK, f"ae_ref_{tag}.nii.gz"))
        keep = np.zeros(truth.shape, bool)
        keep[:, :, 0:truth.shape[2]:SLICE_STEP] = True
        red_ref = ae_ref[..., 0]
        lit = keep & (red_ref > 1e-3)
        for grid in (1, 2):
            name = f"{tag}_grid{grid}"
            runs = [lao(f"al_sparse_{name}", "--rays", 32, "--emission-grid", grid, *ae_args,
                        "--out-ae", os.path.join(WORK, f"ae_sparse_{name}.nii.gz"))[1] for _ in range(REPEATS)]
            updates = [r["ae_update_s"] for r in runs]
            _, full = lao(f"al_full_{name}", "--rays", 32, "--emission-grid", grid, *ae_args,
                          "--out-ae", os.path.join(WORK, f"ae_full_{name}.nii.gz"), "--ae-full")
            ae_sparse = load(os.path.join(WORK, f"ae_sparse_{name}.nii.gz"))
            ae_full = load(os.path.join(WORK, f"ae_full_{name}.nii.gz"))
            red_sparse = ae_sparse[..., 0]
            results["ae"].append({
                "activation": label, "emission_grid": grid, "active_epi_voxels": active,
                "emitting_box_voxels": runs[-1]["emitting_box_voxels"],
                "first_s": float(np.median([r["ae_s"] for r in runs])), "update_s": float(np.median(updates)),
                "update_repeats": updates, "update_incremental": runs[-1]["ae_update_incremental"],
                "changed_box_voxels": runs[-1]["changed_box_voxels"], "full_s": full["ae_full_s"],
                "incremental_vs_full_max": float(np.abs(ae_sparse - ae_full).max()),
                "peak_red": float(red_ref[keep].max()),
                "mae_red_where_lit": float(np.abs(red_sparse - red_ref)[lit].mean()),
                "max_red": float(np.abs(red_sparse - red_ref)[keep].max()),
                "reference_s_projected": ref["ae_s"] * voxels / computed})
            if tag == "large" and grid == 1:
                picture_ae = ae_sparse

    with open(os.path.join(HERE, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    charts(results, load(os.path.join(WORK, "al_fast_32_0.0.nii.gz")), picture_ae, data)
    write_markdown(results)


def charts(results, al, ae, t1):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for method, marker in (("fast", "o"), ("reference", "s")):
        rows = [r for r in results["al"] if r["method"] == method]
        for r in rows:
            label = f"{method} K={r['rays']}" + (f", {r['sweep_step_mm']} mm steps" if r["sweep_step_mm"] else "")
            label += " (projected)" if r["projected"] else ""
            ax.scatter(r["seconds"], r["mae_visible"], marker=marker, s=40)
            ax.annotate(label, (r["seconds"], r["mae_visible"]), fontsize=7, xytext=(4, 3), textcoords="offset points")
    ax.axvline(TARGET_S, color="grey", linestyle="--", linewidth=1)
    ax.text(TARGET_S, ax.get_ylim()[1], " target 2 s", va="top", fontsize=8, color="grey")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("seconds for AL of the whole 181x217x181 T1 (2 cores)")
    ax.set_ylabel("mean |AL - reference K=256|, visible voxels")
    ax.set_title("Local ambient occlusion on Colin27: time against error")
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "al_seconds_vs_error.png"), dpi=120)
    plt.close(fig)

    # The axial slice where the glow is strongest.
    glow = ae.sum(axis=3)
    k = int(np.argmax(glow.sum(axis=(0, 1))))
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.8))
    axes[0].imshow(np.rot90(t1[:, :, k]), cmap="gray")
    axes[0].set_title(f"T1, axial slice {k}")
    im = axes[1].imshow(np.rot90(al[:, :, k]), cmap="magma", vmin=0, vmax=1)
    axes[1].set_title("AL (fast, K=32): ambient light")
    fig.colorbar(im, ax=axes[1], fraction=0.046)
    # As the renderer combines them: tissue grey shaded by AL, plus the glow AE.
    grey = np.clip(t1[:, :, k] / np.percentile(t1, 99.5), 0, 1) * al[:, :, k]
    scale = np.percentile(glow[glow > 0], 99) if np.any(glow > 0) else 1.0
    composite = np.clip(grey[..., None] + ae[:, :, k, :] / scale, 0, 1)
    axes[2].imshow(np.rot90(composite))
    axes[2].set_title("T1 x AL + AE (fast, K=32): the glow")
    for a in axes:
        a.axis("off")
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "al_ae_slice.png"), dpi=110)
    plt.close(fig)


def write_markdown(r):
    lines = ["# Illumination benchmark results", "",
             f"Machine: {r['machine']}. Colin27 T1 {r['volume']}, T1 preset, R = 16 mm, a = 0.4 mm, S = 31.",
             f"Truth: the reference at K = 256 on every {r['slice_step']}th axial slice "
             f"({r['reference_voxels']} voxels, {r['truth_s_slices']:.1f} s). "
             "Reference times for the whole volume are projected from their time per voxel.", "",
             "## AL", "",
             "| method | K | step | seconds (whole volume) | mean err (all) | max err (all) | mean err (visible) | max err (visible) |",
             "|---|---|---|---|---|---|---|---|"]
    for a in r["al"]:
        step = f"{a['sweep_step_mm']} mm" if a["method"] == "fast" and a["sweep_step_mm"] else (
            "1 slice" if a["method"] == "fast" else "D")
        secs = f"{a['seconds']:.2f}" + (" (projected)" if a["projected"] else "")
        lines.append(f"| {a['method']} | {a['rays']} | {step} | {secs} | {a['mae']:.4f} | {a['max']:.3f} | "
                     f"{a['mae_visible']:.4f} | {a['max_visible']:.3f} |")
    fast32 = next(a for a in r["al"] if a["method"] == "fast" and a["rays"] == 32 and not a["sweep_step_mm"])
    verdict = "met" if fast32["seconds"] <= TARGET_S else f"missed by {fast32['seconds'] / TARGET_S:.2f}x"
    spread = ", ".join(f"{x:.2f}" for x in fast32["repeats"])
    lines += ["", f"Target (<= {TARGET_S} s, K = 32, R = 16 mm): fast K = 32 took {fast32['seconds']:.2f} s "
              f"(median of {len(fast32['repeats'])} runs: {spread} s): **{verdict}**.",
              "", "## AE", ""]
    for e in r["ae"]:
        verdict = "met" if e["update_s"] <= 0.1 else f"missed by {e['update_s'] / 0.1:.1f}x"
        grid = "the T1's grid" if e["emission_grid"] == 1 else f"a grid {e['emission_grid']}x coarser"
        lines += [f"### {e['activation']}: {e['active_epi_voxels']} EPI voxels above the emission threshold; AE on {grid}",
                  "",
                  f"- Emitting region: {e['emitting_box_voxels']} T1 voxels (bounding box).",
                  f"- First map (AE from nothing: emission on the T1 grid, then AE of only what it can reach): "
                  f"{e['first_s'] * 1000:.0f} ms.",
                  f"- Next map (each active voxel changed by up to 10%), "
                  f"{'incrementally by the difference' if e['update_incremental'] else 'from scratch'} "
                  f"(changed box {e['changed_box_voxels']} voxels): **{e['update_s'] * 1000:.0f} ms** (median of "
                  f"{', '.join(f'{x * 1000:.0f}' for x in e['update_repeats'])} ms).",
                  f"- Full recomputation (every line of the grid swept): {e['full_s'] * 1000:.0f} ms "
                  f"({e['full_s'] / max(e['update_s'], 1e-9):.0f}x the update); the reference at K = 32 "
                  f"(projected to the whole grid): {e['reference_s_projected']:.0f} s.",
                  f"- Incremental against full: max |difference| {e['incremental_vs_full_max']:.2e}.",
                  f"- Incremental against the reference (K = 32, red channel, peak {e['peak_red']:.3f}): mean "
                  f"{e['mae_red_where_lit']:.4f} where lit, max {e['max_red']:.3f}.",
                  f"- Target (<= 100 ms per AE update): {verdict}.", ""]
    with open(os.path.join(HERE, "results.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
