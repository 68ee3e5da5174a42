#!/usr/bin/python3
"""`neuroglow activity --motion motion.tsv --censor-fd MM` on a short simulated run without
head motion and a motion.tsv with jumps in it (rotation only, translation and rotation,
translation only, and one below the threshold):
- the volumes it prints as censored are those whose FD (Power's, computed here from the
  parameters the motion.tsv was made of: sum of |d translation| + 50 mm x |d rotation|) is
  over MM;
- the map (CCA of the voxel alone, unrestricted: the multiple correlation with the four
  sinusoids, mean and drift removed in the window) equals the one computed here from the
  last window's worth of uncensored volumes at their own acquisition times (a x TR), and
  not the one with the volumes cut out and the later ones moved earlier on the clock;
- the default map (restricted CCA with the spatial filters), sliding window and whole run,
  is the same whatever the censored volumes hold, differs when they are kept, and changes
  when a neighbour of a censored volume changes (none but the censored ones are left out).
Usage: activity_censor_test.py NEUROGLOW DATA_DIR
"""
import os
import re
import subprocess
import sys
import tempfile

import nibabel
import numpy as np
from scipy.spatial.transform import Rotation

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-censor-")
results = []
VOLUMES, TR, PERIOD, WINDOW_S, FD_MM = 60, 2.0, 40.0, 80.0, 0.9


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


sim = os.path.join(work, "sim")
subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data,
                "--labels", "Precentral_L,Precentral_R", "--out", sim, "--volumes", str(VOLUMES), "--cnr", "2",
                "--matrix", "40,40,12", "--voxel", "5", "--motion-mm", "0", "--motion-deg", "0", "--quiet"],
               check=True)
image = nibabel.load(os.path.join(sim, "run.nii.gz"))
series = image.get_fdata(dtype=np.float32)
affine = image.affine
centre = affine[:3, :3] @ ((np.array(series.shape[:3]) - 1) / 2.0) + affine[:3, 3]

# Head position per volume (translation mm, rotation rad about x, y, z): still but for
# one-volume jumps; each makes two FDs, into it and back out.
translation, rotation = np.zeros((VOLUMES, 3)), np.zeros((VOLUMES, 3))
rotation[3] = [0, 0.02, 0]  # rotation only: FD 1.0 (0 mm with no 50 mm arm)
translation[8], rotation[8] = [0.3, 0, 0], [0, 0, 0.008]  # FD 0.7: kept (censored with a 100 mm arm)
translation[30], rotation[30] = [0.5, 0, 0], [0, 0, 0.01]  # FD 1.0, 0.5 from the translation
translation[45] = [0, 0, 1.5]  # translation only: FD 1.5
fd = np.zeros(VOLUMES)
fd[1:] = np.abs(np.diff(translation, axis=0)).sum(axis=1) + 50.0 * np.abs(np.diff(rotation, axis=0)).sum(axis=1)
censored = [a for a in range(VOLUMES) if fd[a] > FD_MM]
check("the jumps make the FDs intended", censored == [3, 4, 30, 31, 45, 46], str(censored))

# motion.tsv (docs/conventions.md): x' = R (x - c) + c + t, R = Rz Ry Rx, c the grid's centre.
motion = os.path.join(work, "motion.tsv")
with open(motion, "w") as out:
    out.write("volume\t" + "\t".join("m%d%d" % (r, c) for r in range(3) for c in range(4)) + "\n")
    for a in range(VOLUMES):
        r = Rotation.from_euler("xyz", rotation[a]).as_matrix()  # extrinsic x, y, z: Rz Ry Rx
        m = np.hstack([r, (centre - r @ centre + translation[a])[:, None]])
        out.write("%d\t" % a + "\t".join("%.12g" % v for v in m.ravel()) + "\n")


def save_run(name, volumes):
    path = os.path.join(work, name + ".nii.gz")
    header = image.header.copy()
    header.set_data_dtype(np.float32)
    nibabel.save(nibabel.Nifti1Image(volumes.astype(np.float32), affine, header), path)
    return path


def activity(run, name, *options, realign=True):
    out = os.path.join(work, name + ".nii.gz")
    printed = subprocess.run([neuroglow, "activity", run, "--period", str(PERIOD), "--tr", str(TR), "--out", out] +
                             (["--motion", motion] if realign else []) + list(options), check=True,
                             capture_output=True, text=True).stdout
    return nibabel.load(out).get_fdata(), printed


run = save_run("run", series)
expected_line = "activity: censored %d of %d volumes over FD 0.9 mm: %s" % (
    len(censored), VOLUMES, " ".join(str(a) for a in censored))
alone, printed = activity(run, "alone", "--censor-fd", "0.9", "--unrestricted", "--no-spatial-filters")
check("it prints the censored volumes, those with FD over 0.9 mm", expected_line in printed.splitlines(),
      "\n      wanted: %s\n      printed: %s" % (expected_line, printed.strip().replace("\n", "\n               ")))
check("the summary line is still there", re.search(r"^activity: 60 volumes, window 40 volumes, Neff", printed, re.M))
alone_kept, printed = activity(run, "alone-kept", "--unrestricted", "--no-spatial-filters", realign=False)
check("nothing is said of censoring without --censor-fd", "censored" not in printed)


def window_correlation(times, volumes):
    """|rho| of the voxel alone against [sin wt, sin 2wt, cos wt, cos 2wt], mean and linear
    drift removed from both sides: the multiple correlation coefficient."""
    w = 2 * np.pi / PERIOD
    x = np.stack([np.sin(w * times), np.sin(2 * w * times), np.cos(w * times), np.cos(2 * w * times)], axis=1)
    drift = np.stack([np.ones_like(times), times], axis=1)
    y = volumes.reshape(-1, len(times)).T.astype(np.float64)
    x -= drift @ np.linalg.lstsq(drift, x, rcond=None)[0]
    y -= drift @ np.linalg.lstsq(drift, y, rcond=None)[0]
    fitted = x @ np.linalg.lstsq(x, y, rcond=None)[0]
    total = (y * y).sum(axis=0)
    rho = np.sqrt(np.divide((fitted * y).sum(axis=0), total, out=np.zeros_like(total), where=total > 0))
    return rho.reshape(volumes.shape[:3])


kept = [a for a in range(VOLUMES) if a not in censored][-int(WINDOW_S / TR):]
brain = alone != 0
expected = window_correlation(TR * np.array(kept, dtype=float), series[..., kept])
error = np.abs(np.abs(alone) - expected)[brain].max()
check("the map is that of the last 40 uncensored volumes at their own times", brain.sum() > 1000 and error < 1e-3,
      "(%d voxels, max |rho| error %.2g)" % (brain.sum(), error))
moved = window_correlation(TR * np.arange(len(kept), dtype=float), series[..., kept])
apart = np.abs(np.abs(alone) - moved)[brain].max()
check("not that of the same volumes moved earlier on the clock", apart > 0.05, "(max |rho| apart %.2g)" % apart)
everything = window_correlation(TR * np.arange(20, 60, dtype=float), series[..., 20:60])
apart = np.abs(np.abs(alone_kept) - everything)[brain].max()
check("without --censor-fd (nor --motion) the map is the last 40 volumes' (the reference agrees)", apart < 1e-3,
      "(max |rho| error %.2g)" % apart)
apart = np.abs(alone - alone_kept)[brain].max()
check("censoring changes the map", apart > 0.05, "(max |rho| apart %.2g)" % apart)

# The default map: whatever the censored volumes hold, it is the same; a change in a
# neighbour of a censored volume changes it.
spoiled = series.copy()
spoiled[..., censored] = 1.5 * series[..., censored] + 50.0 * np.random.default_rng(1).standard_normal(
    series.shape[:3] + (len(censored),))
spoiled = save_run("run-spoiled", spoiled)
neighbours = series.copy()
for a in (29, 32, 44, 47):
    neighbours[..., a] = 1.2 * series[..., a]
neighbours = save_run("run-neighbours", neighbours)
for mode in ([], ["--whole-run"]):
    what = "whole run" if mode else "sliding window"
    clean, _ = activity(run, "clean", "--censor-fd", "0.9", *mode)
    spoiled_map, _ = activity(spoiled, "spoiled", "--censor-fd", "0.9", *mode)
    check("%s: the censored volumes' contents do not reach the map" % what, np.array_equal(clean, spoiled_map),
          "(max apart %.2g)" % np.abs(clean - spoiled_map).max())
    clean_kept, _ = activity(run, "clean-kept", *mode)
    spoiled_kept, _ = activity(spoiled, "spoiled-kept", *mode)
    apart = np.abs(clean_kept - spoiled_kept).max()
    check("%s: they do without --censor-fd" % what, apart > 0.05, "(max apart %.2g)" % apart)
    neighbours_map, _ = activity(neighbours, "neighbours", "--censor-fd", "0.9", *mode)
    apart = np.abs(clean - neighbours_map).max()
    check("%s: their neighbours do" % what, apart > 0.01, "(max apart %.2g)" % apart)

subprocess.run(["rm", "-rf", work])
print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
