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

AE: simulated activations (`neuroglow simulate`, their true fMRI->T1 matrices) through the
emission preset: the left precentral gyrus, its core, both precentral gyri, and the left
precentral with the right middle occipital gyrus (two clusters far apart). Per activation
and emission grid (1 and 2 mm): the update after a new map (runs of several updates, the
first of each run timed as the old path times it), the old path in the same run
(NEUROGLOW_OLD: the `neuroglow` built before the change, interleaved run for run), the
full recomputation, and the errors against the reference AE at K = 32 on the same slices.

Pictures: an axial slice of AL and of AE, so a reader can see the shadows and the glow.

Usage: [NEUROGLOW_OLD=old/neuroglow] run_benchmark.py   (writes results.md, results.json,
printed.log's content on stdout, and PNG charts here)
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
# The path before the change, for same-run ratios (built from commit 16d4c34; see README.md).
OLD = os.environ.get("NEUROGLOW_OLD")
DATA = os.environ.get("NEUROGLOW_DATA", os.path.expanduser("~/.cache/neuroglow/data"))
WORK = os.environ.get("NEUROGLOW_BENCH_WORK") or tempfile.mkdtemp(prefix="neuroglow-lao-bench-")
os.makedirs(WORK, exist_ok=True)
T1 = os.path.join(DATA, "ch2.nii.gz")
SLICE_STEP = 12
TARGET_S = 1.0  # AL, the design target
REPEATS = 5  # runs of the timed settings the targets are about (this VM's timings vary by ~20%)
UPDATES = 8  # AE updates per run after the first (--repeat), back and forth between the two maps
AE_TARGET_S = 0.05
CASES = [  # (tag, label, atlas labels, keep only the ~150 most active voxels)
    ("left", "left precentral gyrus", "Precentral_L", False),
    ("core", "its core (the ~150 most active voxels, ties kept)", "Precentral_L", True),
    ("both", "both precentral gyri", "Precentral_L,Precentral_R", False),
    ("apart", "left precentral and right middle occipital gyri", "Precentral_L,Occipital_Mid_R", False),
]


def lao(name, *args, binary=None, al=True):
    """One `neuroglow lao` run (AL written to WORK/name.nii.gz unless al is False); its report."""
    out = os.path.join(WORK, name + ".nii.gz")
    cmd = [binary or NEUROGLOW, "lao", "--volume", T1] + (["--out", out] if al else []) + [str(a) for a in args]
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


def load_average():
    return open("/proc/loadavg").read().split()[:3]


def main():
    machine = f"{platform.node()}: {os.cpu_count()} cores, " + next(
        (l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"machine: {machine}; load average {' '.join(load_average())}", flush=True)
    t1 = nibabel.load(T1)
    voxels = int(np.prod(t1.shape))
    computed = int(np.prod(t1.shape[:2])) * len(range(0, t1.shape[2], SLICE_STEP))
    results = {"machine": machine, "load_before": load_average(), "old_binary": bool(OLD),
               "volume": list(t1.shape), "slice_step": SLICE_STEP, "reference_voxels": computed, "al": [], "ae": []}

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
        repeats, old = [], []
        if method == "fast" and rays == 32 and not step:  # the target's setting: how much it varies here
            # REPEATS runs, each paired with a run of the old path (NEUROGLOW_OLD) just before it.
            for _ in range(REPEATS):
                if OLD:
                    old.append(lao(name + "_old", *args, binary=OLD)[1]["al_s"])
                repeats.append(lao(name, *args)[1]["al_s"])
            seconds = float(np.median(repeats))
        projected = method == "reference"
        if projected:
            seconds = seconds * voxels / computed
        results["al"].append({"method": method, "rays": rays, "sweep_step_mm": step, "seconds": seconds,
                              "repeats": repeats, "old_repeats": old,
                              "old_seconds": float(np.median(old)) if old else None,
                              "old_ratio": float(np.median(np.array(old) / np.array(repeats))) if old else None,
                              "projected": projected, **e})

    results["ae"] = ae_cases(truth.shape)
    picture_ae = load(os.path.join(WORK, "ae_new_left_grid1.nii.gz"))
    results["load_after"] = load_average()
    with open(os.path.join(HERE, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    charts(results, load(os.path.join(WORK, "al_fast_32_0.0.nii.gz")), picture_ae, data)
    write_markdown(results)


def activation_maps(tag, labels, core):
    """The simulated activation of `labels` and the next TR's map (each active voxel changed by
    up to 10%, as consecutive CCA maps do); with `core` only the ~150 most active voxels."""
    run = os.path.join(WORK, "run_" + labels.replace(",", "_"))
    if not os.path.exists(os.path.join(run, "truth", "activation.nii.gz")):
        subprocess.run([NEUROGLOW, "simulate", "--t1", T1, "--atlas", os.path.join(DATA, "aal.nii.gz"),
                        "--labels", labels, "--volumes", "4", "--out", run, "--quiet"], check=True, capture_output=True)
    image = nibabel.load(os.path.join(run, "truth", "activation.nii.gz"))
    first = np.asarray(image.dataobj, dtype=np.float32)
    if core:
        first = np.where(first >= np.sort(first.ravel())[-150], first, 0.0)
    rng = np.random.default_rng(1)
    following = first * (1.0 + 0.1 * rng.uniform(-1, 1, first.shape)) * (first > 0)
    paths = []
    for name, values in ((f"activation_{tag}.nii.gz", first), (f"activation_{tag}_next.nii.gz", following)):
        paths.append(os.path.join(WORK, name))
        nibabel.save(nibabel.Nifti1Image(values.astype(np.float32), image.affine), paths[-1])
    return paths[0], paths[1], os.path.join(run, "truth", "fmri_to_t1.txt"), int((first > 0.3).sum())


def ae_cases(shape):
    """AE per activation and emission grid: the update after a new map by the new path (runs of
    1 + UPDATES updates, no AL) and by the old (NEUROGLOW_OLD, one update per run), run for run
    interleaved; the full recomputation; errors against the reference at K = 32."""
    rows = []
    keep = np.zeros(shape, bool)
    keep[:, :, 0:shape[2]:SLICE_STEP] = True
    for tag, label, labels, core in CASES:
        print(f"AE: {label}", flush=True)
        now, following, xfm, active = activation_maps(tag, labels, core)
        ae_args = ["--activity", now, "--update-activity", following, "--xfm", xfm]
        ref_path = os.path.join(WORK, f"ae_ref_{tag}.nii.gz")
        _, ref = lao(f"ref_{tag}", "--method", "reference", "--rays", 32, "--slice-step", SLICE_STEP, *ae_args,
                     "--out-ae", ref_path, al=False)
        red_ref = load(ref_path)[..., 0]
        lit = keep & (red_ref > 1e-3)
        for grid in (1, 2):
            name = f"{tag}_grid{grid}"
            new_path = os.path.join(WORK, f"ae_new_{name}.nii.gz")
            new, old = [], []
            for _ in range(REPEATS):  # pairs of runs: the old path's, then the new's
                if OLD:
                    old.append(lao(f"old_{name}", "--rays", 32, "--emission-grid", grid, *ae_args,
                                   "--out-ae", os.path.join(WORK, f"ae_old_{name}.nii.gz"), binary=OLD)[1])
                new.append(lao(f"new_{name}", "--rays", 32, "--emission-grid", grid, *ae_args, "--repeat", UPDATES,
                               "--out-ae", new_path, al=False)[1])
            full_path = os.path.join(WORK, f"ae_full_{name}.nii.gz")
            _, full = lao(f"full_{name}", "--rays", 32, "--emission-grid", grid, *ae_args, "--out-ae", full_path,
                          "--ae-full", al=False)
            if OLD:  # the old path's one update against its full recomputation (T1 grid files)
                old_full_path = os.path.join(WORK, f"ae_oldfull_{name}.nii.gz")
                lao(f"oldfull_{name}", "--rays", 32, "--emission-grid", grid, *ae_args, "--out-ae", old_full_path,
                    "--ae-full", binary=OLD)
                old_vs_full = float(np.abs(load(os.path.join(WORK, f"ae_old_{name}.nii.gz")) - load(old_full_path)).max())
            ae_new, ae_full = load(new_path), load(full_path)
            red = ae_new[..., 0]
            first_updates = [r["ae_update_s"] for r in new]
            in_run = [x for r in new for x in r["ae_update_repeats_s"][1:]]
            cpu_in_run = [x for r in new for x in r["ae_update_cpu_repeats_s"][1:]]
            row = {
                "case": tag, "activation": label, "emission_grid": grid, "active_epi_voxels": active,
                "emitting_box_voxels": new[-1]["emitting_box_voxels"], "changed_box_voxels": new[-1]["changed_box_voxels"],
                "clusters": new[-1]["ae_clusters"], "update_clusters": new[-1]["ae_update_clusters"],
                "swept_voxels": new[-1]["ae_update_swept_voxels"], "box_voxels": new[-1]["ae_box_voxels"],
                "first_s": float(np.median([r["ae_s"] for r in new])),
                "update_s": float(np.median(first_updates)), "update_runs": first_updates,
                "update_in_run_s": float(np.median(in_run)), "update_in_run_cpu_s": float(np.median(cpu_in_run)),
                "to_t1_s": float(np.median([r["ae_to_t1_s"] for r in new])),
                "full_s": full["ae_full_s"],
                "incremental_vs_full_one_update": full["ae_incremental_vs_full_max"],
                "incremental_vs_full_max": float(np.abs(ae_new - ae_full).max()),
                "peak_red": float(red_ref[keep].max()),
                "mae_red_where_lit": float(np.abs(red - red_ref)[lit].mean()),
                "max_red": float(np.abs(red - red_ref)[keep].max()),
                "reference_s_projected": ref["ae_s"] * int(np.prod(shape)) / int(keep.sum())}
            if old:
                row["old_update_runs"] = [r["ae_update_s"] for r in old]
                row["old_update_s"] = float(np.median(row["old_update_runs"]))
                row["old_ratio"] = float(np.median(np.array(row["old_update_runs"]) / np.array(first_updates)))
                red_old = load(os.path.join(WORK, f"ae_old_{name}.nii.gz"))[..., 0]
                row["old_mae_red_where_lit"] = float(np.abs(red_old - red_ref)[lit].mean())
                row["old_incremental_vs_full_max"] = old_vs_full
            rows.append(row)
            print(f"  {name}: {json.dumps(row)}", flush=True)
    return rows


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
    ax.text(TARGET_S, ax.get_ylim()[1], f" target {TARGET_S:g} s", va="top", fontsize=8, color="grey")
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
             f"Machine: {r['machine']}; load average (1, 5, 15 min) {', '.join(r['load_before'])} at the start, "
             f"{', '.join(r['load_after'])} at the end (a VM shared with other builds: compare the old and new "
             "paths by their same-run ratios). "
             f"Colin27 T1 {r['volume']}, T1 preset, R = 16 mm, a = 0.4 mm, S = 31.",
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
    spread = ", ".join(f"{x:.2f}" for x in fast32["repeats"])
    lines += ["", f"Fast K = 32 (the design target is <= 1 s): {fast32['seconds']:.2f} s, median of "
              f"{len(fast32['repeats'])} runs ({spread} s)."]
    if fast32.get("old_seconds"):
        lines += [f"The old path in the same run, each of its runs just before one of the new: {fast32['old_seconds']:.2f} s "
                  f"(median of {', '.join(f'{x:.2f}' for x in fast32['old_repeats'])} s); old / new, median of the "
                  f"pairs: **{fast32['old_ratio']:.2f}x**."]
    lines += ["", "## AE: the update after a new map", "",
              "Each run: the first map, then the next (each active voxel changed by up to 10%) and "
              f"{UPDATES} more updates back and forth. 'Update' is the first update of each run (median of "
              f"{REPEATS} runs), as the old path measures it (one update per run, each run just before one of the "
              "new); old / new is the median of the pairs' ratios. 'In run' is the median of the later updates, "
              "wall and CPU (both threads). Errors: the red channel against the reference at K = 32, mean where lit "
              "(red > 0.001) and max, over the reference's slices.", "",
              f"Incremental against full: the largest difference from the full recomputation after one update "
              f"(emission grid; the old path's on the T1 grid) and after the {1 + UPDATES} updates of a run (T1 grid).", "",
              "| activation (EPI voxels) | AE grid | clusters swept | update | in run (wall / CPU) | old path | "
              "old / new | incremental vs full: 1 update (old) / runs | mean / max error (peak) | old path's mean error |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for e in r["ae"]:
        grid = "1 mm (T1)" if e["emission_grid"] == 1 else f"{e['emission_grid']} mm"
        old = f"{e['old_update_s'] * 1000:.0f} ms" if "old_update_s" in e else "-"
        ratio = f"**{e['old_ratio']:.2f}x**" if "old_ratio" in e else "-"
        old_err = f"{e['old_mae_red_where_lit']:.4f}" if "old_mae_red_where_lit" in e else "-"
        old_drift = f" ({e['old_incremental_vs_full_max']:.1e})" if "old_incremental_vs_full_max" in e else ""
        lines.append(f"| {e['activation']} ({e['active_epi_voxels']}) | {grid} | {e['update_clusters']} | "
                     f"**{e['update_s'] * 1000:.0f} ms** | {e['update_in_run_s'] * 1000:.0f} / "
                     f"{e['update_in_run_cpu_s'] * 1000:.0f} ms | {old} | {ratio} | {e['incremental_vs_full_one_update']:.1e}{old_drift} / "
                     f"{e['incremental_vs_full_max']:.1e} | "
                     f"{e['mae_red_where_lit']:.4f} / {e['max_red']:.3f} ({e['peak_red']:.2f}) | {old_err} |")
    lines += ["", "Per case (medians; ms):", ""]
    for e in r["ae"]:
        verdict = "met" if e["update_s"] <= AE_TARGET_S else f"missed by {e['update_s'] / AE_TARGET_S:.1f}x"
        lines.append(f"- {e['activation']}, {e['emission_grid']} mm grid: first map {e['first_s'] * 1000:.0f}; update "
                     f"{e['update_s'] * 1000:.0f} (runs: {', '.join(f'{x * 1000:.0f}' for x in e['update_runs'])}"
                     + (f"; old path: {', '.join(f'{x * 1000:.0f}' for x in e['old_update_runs'])}" if "old_update_runs" in e else "")
                     + f"); full recomputation {e['full_s'] * 1000:.0f}; AE to the T1 grid when asked for "
                     f"{e['to_t1_s'] * 1000:.0f}; emitting boxes {e['emitting_box_voxels']} voxels, {e['clusters']} "
                     f"cluster(s), swept reach {e['swept_voxels']} voxels, AmbientEmissionBox {e['box_voxels']} voxels; "
                     f"reference K = 32 projected to the whole grid {e['reference_s_projected']:.0f} s. "
                     f"Target (<= {AE_TARGET_S * 1000:.0f} ms): {verdict}.")
    with open(os.path.join(HERE, "results.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
