#!/usr/bin/python3
"""Motion regressors under head motion: calibration and detection, with and without them.

Simulated runs (Colin27, 64x64x22 at 3.75 mm, TR 2 s, 100 volumes, 40 s blocks) with the
simulator's head motion (1.5 mm, 1.5 degrees peak), realigned with NeuroGlow's own estimates
(`neuroglow motion-correct`, not the truth), then `neuroglow activity` over the last 80 s
window and over the whole run, for CCA and GLM, with `--nuisance` none, motion and
motion-derivatives:
  - null runs (no activation): the false-positive rate at nominal p 0.05 and 0.001 over the
    brain (the calibration under motion; target within 20% of nominal);
  - active runs (AAL precentral gyri, CNR 2): the share of the activation that FDR q 0.05
    finds, and the share of FDR discoveries outside it.
Writes motion_nuisance.md / .json here (or --out DIR). Rerun:
  NEUROGLOW=build/Logic/CLI/neuroglow NEUROGLOW_DATA=~/.cache/neuroglow/data \\
    /usr/bin/python3 Testing/Benchmarks/activity/motion_nuisance.py [--seeds 3]
"""
import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile

import nibabel
import numpy

here = os.path.dirname(os.path.abspath(__file__))
neuroglow = os.environ.get("NEUROGLOW", os.path.join(here, "../../../build/Logic/CLI/neuroglow"))
data = os.environ.get("NEUROGLOW_DATA", os.path.expanduser("~/.cache/neuroglow/data"))
NUISANCE = {"none": [], "motion": ["--nuisance", "motion"], "motion+derivatives": ["--nuisance", "motion-derivatives"]}


def run(*args):
    done = subprocess.run([neuroglow, *args], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(args), done.stderr))
    return done.stdout


def simulate(folder, seed, active):
    labels = ["--labels", "Precentral_L,Precentral_R"] if active else []
    run("simulate", "--t1", os.path.join(data, "ch2.nii.gz"), "--atlas", os.path.join(data, "aal.nii.gz"), *labels,
        "--out", folder, "--volumes", "100", "--cnr", "2", "--seed", str(seed), "--quiet")
    run("motion-correct", os.path.join(folder, "run.nii.gz"), "--out", os.path.join(folder, "mc"))


def brain_mask(folder):
    mean = numpy.asarray(nibabel.load(os.path.join(folder, "run.nii.gz")).dataobj, dtype=float).mean(axis=3)
    return mean > 0.15 * numpy.percentile(mean, 98)


def analyse(folder, method, nuisance, whole_run):
    out = os.path.join(folder, "map-%s-%s-%s" % (method, nuisance, "whole" if whole_run else "window"))
    printed = run("activity", os.path.join(folder, "run.nii.gz"), "--period", "40", "--method", method,
                  "--motion", os.path.join(folder, "mc", "motion.tsv"), *NUISANCE[nuisance],
                  *(["--whole-run"] if whole_run else []), "--out", out + ".nii.gz", "--pvalue", out + "_p.nii.gz",
                  "--fdr", "0.05")
    neff = float(re.search(r"Neff ([0-9.]+)", printed).group(1))
    fdr = re.search(r"FDR q = 0.05: p <= ([0-9.e+-]+)", printed)
    return numpy.asarray(nibabel.load(out + "_p.nii.gz").dataobj, dtype=float), neff, float(fdr.group(1))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--out", default=here)
    args = parser.parse_args()
    work = tempfile.mkdtemp(prefix="neuroglow-motion-nuisance-")
    rows = []
    for seed in range(1, args.seeds + 1):
        for active in (False, True):
            folder = os.path.join(work, "%s-%d" % ("active" if active else "null", seed))
            simulate(folder, seed, active)
            brain = brain_mask(folder)
            truth = numpy.asarray(nibabel.load(os.path.join(folder, "truth", "activation.nii.gz")).dataobj) > 0.5
            for method in ("cca", "glm"):
                for whole_run in (False, True):
                    for nuisance in NUISANCE:
                        p, neff, threshold = analyse(folder, method, nuisance, whole_run)
                        row = {"seed": seed, "active": active, "method": method, "nuisance": nuisance,
                               "window": "whole run" if whole_run else "80 s", "neff": neff}
                        if active:
                            found = (p <= threshold) & (threshold > 0)
                            row["tpr_fdr"] = float((found & truth).sum() / truth.sum())
                            row["false_share_fdr"] = float((found & ~truth & brain).sum() / max(1, found.sum()))
                        else:
                            row["fpr_005"] = float((p[brain] < 0.05).mean())
                            row["fpr_0001"] = float((p[brain] < 0.001).mean())
                        print(json.dumps(row), flush=True)
                        rows.append(row)
    write(rows, args.out)


def write(rows, out):
    def mean(key, **match):
        values = [r[key] for r in rows if all(r[k] == v for k, v in match.items()) and key in r]
        return sum(values) / len(values)

    lines = ["# Motion regressors under head motion (1.5 mm / 1.5 degrees, own realignment)", "",
             "Machine: %s, %d cores; `%s`." % (platform.processor() or platform.machine(), os.cpu_count(), neuroglow),
             "Means over %d seeds; FPR target 0.04-0.06 at 0.05 and 0.0008-0.0012 at 0.001." %
             len({r["seed"] for r in rows}), "",
             "| method | window | nuisance | null FPR at 0.05 (x nominal) | at 0.001 (x nominal) | Neff (null) "
             "| FDR q 0.05 finds of the activation | FDR discoveries outside it |",
             "|---|---|---|---|---|---|---|---|"]
    for method in ("cca", "glm"):
        for window in ("80 s", "whole run"):
            for nuisance in NUISANCE:
                m = dict(method=method, window=window, nuisance=nuisance)
                f05, f001 = mean("fpr_005", active=False, **m), mean("fpr_0001", active=False, **m)
                lines.append("| %s | %s | %s | %.4f (%.2fx) | %.5f (%.2fx) | %.1f | %.1f%% | %.1f%% |" % (
                    method.upper(), window, nuisance, f05, f05 / 0.05, f001, f001 / 0.001,
                    mean("neff", active=False, **m), 100 * mean("tpr_fdr", active=True, **m),
                    100 * mean("false_share_fdr", active=True, **m)))
    text = "\n".join(lines) + "\n"
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "motion_nuisance.md"), "w") as f:
        f.write(text)
    with open(os.path.join(out, "motion_nuisance.json"), "w") as f:
        json.dump(rows, f, indent=1)
    print(text)


if __name__ == "__main__":
    main()
