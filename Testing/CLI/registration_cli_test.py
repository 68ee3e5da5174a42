#!/usr/bin/python3
"""`neuroglow motion-correct` and `neuroglow coregister` on simulated runs with ground truth,
checked with nibabel and numpy only (independent of NeuroGlow's code): the motion estimates
against truth/motion.tsv by FSL rmsdiff's RMS deviation over a 50 mm sphere; motion.par
rebuilds motion.tsv; fd.tsv is Power's FD of motion.par; the corrected run varies less over
time than the raw one; the co-registration matrix against truth/fmri_to_t1.txt. Also the
real nitime run goes through and every volume gets a row.
Usage: registration_cli_test.py NEUROGLOW DATA_DIR
"""
import json
import os
import subprocess
import sys
import tempfile

import nibabel
import numpy as np

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-reg-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def run(*args):
    out = subprocess.run([neuroglow] + list(args), check=True, capture_output=True, text=True)
    return json.loads(out.stdout) if out.stdout.strip().startswith("{") else out


def motion_tsv(path):
    rows = [l.split() for l in open(path).read().strip().splitlines()[1:]]
    mats = []
    for r in rows:
        m = np.eye(4)
        m[:3, :] = np.array([float(x) for x in r[1:13]]).reshape(3, 4)
        mats.append(m)
    return mats


def rms_deviation(a, b, centre, radius=50.0):
    m = a @ np.linalg.inv(b) - np.eye(4)
    A, t = m[:3, :3], m[:3, :3] @ centre + m[:3, 3]
    return np.sqrt(radius ** 2 / 5.0 * np.trace(A.T @ A) + t @ t)


def rigid(p, centre):
    rx, ry, rz, tx, ty, tz = p
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    r = (np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]]) @
         np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]]))
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = centre - r @ centre + np.array([tx, ty, tz])
    return m


def simulate(out, *extra):
    subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data,
                    "--labels", "Precentral_L,Precentral_R", "--out", out, "--quiet"] + list(extra), check=True)


# Motion correction of a 40-volume run with 1.5 mm / 1.5 deg of motion at SNR 100.
sim = os.path.join(work, "sim")
simulate(sim, "--volumes", "40", "--seed", "5")
mc = os.path.join(work, "mc")
report = run("motion-correct", os.path.join(sim, "run.nii.gz"), "--out", mc, "--write-corrected")
centre = np.array(report["centre_mm"])
est, truth = motion_tsv(os.path.join(mc, "motion.tsv")), motion_tsv(os.path.join(sim, "truth", "motion.tsv"))
check("one estimate per volume, the reference's the identity", len(est) == 40 and np.allclose(est[0], np.eye(4), atol=1e-6))
errors = np.array([rms_deviation(a, b, centre) for a, b in zip(est, truth)])
moved = np.array([rms_deviation(b, np.eye(4), centre) for b in truth])
check("the head really moved", moved.max() > 1.0, "peak %.2f mm" % moved.max())
# The slab over the motor cortex is the hardest placement (brain leaves through its top
# edge); the benchmark measures the 0.1 mm target over several seeds and placements.
check("median RMS error < 0.12 mm", np.median(errors) < 0.12, "%.3f mm" % np.median(errors))
check("worst RMS error < 0.3 mm", errors.max() < 0.3, "%.3f mm" % errors.max())
check("per-volume ms reported", len(report["ms"]) == 40 and all(ms > 0 for ms in report["ms"]))

par = np.loadtxt(os.path.join(mc, "motion.par"))
rebuilt = [rigid(p, centre) for p in par]
check("motion.par rebuilds motion.tsv", max(np.abs(a - b).max() for a, b in zip(rebuilt, est)) < 1e-4)
fd = np.loadtxt(os.path.join(mc, "fd.tsv"), skiprows=1)[:, 1]
diff = np.abs(np.diff(par, axis=0))
power = np.concatenate([[0.0], diff[:, 3:].sum(axis=1) + 50.0 * diff[:, :3].sum(axis=1)])
check("fd.tsv is Power's FD of motion.par", np.allclose(fd, power, atol=1e-4), "max %.3f mm" % fd.max())

raw = nibabel.load(os.path.join(sim, "run.nii.gz")).get_fdata()
corrected = nibabel.load(os.path.join(mc, "corrected.nii.gz")).get_fdata()
check("corrected run has the run's shape", corrected.shape == raw.shape)
inner = (slice(4, -4), slice(4, -4), slice(3, -3))
brain = raw[..., 0][inner] > 0.5 * raw[..., 0][inner].max()
raw_sd = raw[inner][brain].std(axis=-1).mean()
cor_sd = corrected[inner][brain].std(axis=-1).mean()
check("realigned voxels vary less over time", cor_sd < 0.7 * raw_sd, "temporal SD %.1f -> %.1f" % (raw_sd, cor_sd))

# Co-registration: an EPI placed 5 mm / 5 deg off the T1 is brought back within 1 mm.
off = os.path.join(work, "offset")
simulate(off, "--volumes", "2", "--seed", "8", "--fmri-offset", "4,-3,2,3,-4,3")
xfm = os.path.join(work, "xfm.txt")
co = run("coregister", "--moving", os.path.join(off, "run.nii.gz") + ",0", "--fixed", "%s/ch2.nii.gz" % data,
         "--out", xfm)
img = nibabel.load(os.path.join(off, "run.nii.gz"))
epi_centre = (img.affine @ np.append((np.array(img.shape[:3]) - 1) / 2.0, 1.0))[:3]
found, true = np.loadtxt(xfm), np.loadtxt(os.path.join(off, "truth", "fmri_to_t1.txt"))
check("the applied offset is large", rms_deviation(true, np.eye(4), epi_centre) > 6.0)
err = rms_deviation(found, true, epi_centre)
check("co-registration within 1 mm of the truth", err < 1.0, "%.2f mm, metric %.3f, %.0f ms" % (err, co["metric"], co["ms"]))
check("printed matrix is the written one", np.allclose(np.array(co["matrix"]), found, atol=1e-5))

# The real nitime run: 40 volumes in, 40 rows out, every one finite.
real = os.path.join(work, "real")
rep = run("motion-correct", "%s/fmri1.nii.gz" % data, "--out", real)
rows = motion_tsv(os.path.join(real, "motion.tsv"))
check("real run: a row per volume, all finite", len(rows) == 40 and all(np.isfinite(m).all() for m in rows))
quality = open(os.path.join(real, "quality.tsv")).read().strip().splitlines()
check("real run: quality.tsv has a row per volume", len(quality) == 41, quality[0])

print("%d of %d checks passed" % (sum(results), len(results)))
sys.exit(0 if all(results) else 1)
