#!/usr/bin/python3
"""T1 from DICOM: how long `neuroglow t1` takes to read a classic one-file-per-slice T1
series, against dcm2niix converting the same folder in the same run, and whether both put it
at the same place.

Colin27 (ch2.nii.gz, 181x217x181 at 1 mm) is written with pydicom as an oblique series (10 and
6 degrees, 181 files, shuffled names, int16 with rescaling; Testing/Scripts/t1_dicom_fixtures.py).
Each reader runs --repeats times from a warm file cache; the medians are compared (a ratio:
machines here differ by up to 2x). `neuroglow t1` reads (ReadAnatomy: headers first, then the
decode in its worker process) and writes the NIfTI; dcm2niix converts and writes too.
Writes results.json and results.md here and prints what it measured.
Usage: run_benchmark.py [--build DIR] [--data DIR] [--repeats N]
"""
import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time

import nibabel
import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.abspath(os.path.join(here, "..", "..", ".."))
sys.path.insert(0, os.path.join(root, "Testing", "Scripts"))
import t1_dicom_fixtures as fixtures  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("--build", default=os.path.join(root, "build"))
parser.add_argument("--data", default=os.path.expanduser("~/.cache/neuroglow/data"))
parser.add_argument("--repeats", type=int, default=7)
args = parser.parse_args()
neuroglow = os.path.join(args.build, "Logic", "CLI", "neuroglow")
work = tempfile.mkdtemp(prefix="neuroglow-t1-bench-")
printed = []


def say(line):
    print(line, flush=True)
    printed.append(line)


ch2 = nibabel.load(os.path.join(args.data, "ch2.nii.gz"))
values = np.asarray(ch2.dataobj).astype(np.float32)
turn = fixtures.rotation(10.0, 6.0)
series = os.path.join(work, "series")
affine = fixtures.write_oblique_series(series, values, (1.0, 1.0, 1.0), turn, np.array([-90.0, -126.0, -72.0]),
                                       "1.2.826.0.1.3680043.8.498.1")
say("machine: %s, %d cores, load average %.2f; series: %d files of %dx%d, %.1f MB" % (
    platform.platform(), os.cpu_count(), os.getloadavg()[0], len(os.listdir(series)), values.shape[0],
    values.shape[1], sum(os.path.getsize(os.path.join(series, f)) for f in os.listdir(series)) / 1e6))


def timed(command):
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True)
    return time.perf_counter() - start


ours, theirs = [], []
for n in range(args.repeats + 1):  # the first of each warms the file cache and is not counted
    out = os.path.join(work, "ours.nii")  # uncompressed, as dcm2niix -z n writes
    t = timed([neuroglow, "t1", series, "--out", out])
    folder = os.path.join(work, "dcm2niix-%d" % n)
    os.makedirs(folder)
    u = timed(["dcm2niix", "-z", "n", "-b", "n", "-p", "n", "-f", "t1", "-o", folder, series])
    if n > 0:
        ours.append(t)
        theirs.append(u)
mine = nibabel.load(os.path.join(work, "ours.nii"))
ref = nibabel.load(os.path.join(folder, sorted(f for f in os.listdir(folder) if f.endswith(".nii"))[0]))
corner_error = float(np.abs(fixtures.corners(mine.affine, mine.shape) - fixtures.corners(ref.affine, ref.shape)).max())
result = {
    "neuroglow_t1_s": {"median": float(np.median(ours)), "all": ours},
    "dcm2niix_s": {"median": float(np.median(theirs)), "all": theirs},
    "ratio_neuroglow_over_dcm2niix": float(np.median(ours) / np.median(theirs)),
    "corner_error_mm": corner_error,
    "files": len(os.listdir(series)),
    "machine": {"platform": platform.platform(), "cores": os.cpu_count()},
}
say("neuroglow t1: median %.3f s; dcm2niix: median %.3f s (ratio %.2f); grid corners agree to %.2g mm" % (
    result["neuroglow_t1_s"]["median"], result["dcm2niix_s"]["median"], result["ratio_neuroglow_over_dcm2niix"],
    corner_error))
json.dump(result, open(os.path.join(here, "results.json"), "w"), indent=2)
with open(os.path.join(here, "results.md"), "w") as md:
    md.write("| reader | median s (%d runs) |\n|---|---|\n| `neuroglow t1` | %.3f |\n| `dcm2niix` | %.3f |\n\n"
             % (args.repeats, result["neuroglow_t1_s"]["median"], result["dcm2niix_s"]["median"]))
    md.write("```\n" + "\n".join(printed) + "\n```\n")
shutil.rmtree(work)
