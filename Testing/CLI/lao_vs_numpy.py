#!/usr/bin/python3
"""`neuroglow lao` against an independent numpy/scipy implementation of docs/method.md's sums, on
a block of the real Colin27 T1 given an oblique, anisotropic geometry (so world millimetres,
not voxel steps, must drive the rays), with an activity map on its own coarser, rotated grid
and a non-identity fMRI->T1 matrix:
- the CLI's reference AL and AE agree with numpy's at sampled voxels (same rays: the
  Fibonacci spiral; trilinear sampling with zero beyond the last voxel centre);
- the fast method stays within its stated bound of them (mean |AL error| <= 0.015);
- AL is exactly 1 in empty space and lies in [0, 1].
Usage: lao_vs_numpy.py NEUROGLOW DATA_DIR
"""
import json
import os
import subprocess
import sys
import tempfile

import nibabel
import numpy as np
from scipy.ndimage import map_coordinates

neuroglow, data = sys.argv[1], sys.argv[2]
root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
work = tempfile.mkdtemp(prefix="neuroglow-lao-")
results = []
K, R, A, S = 16, 10.0, 0.4, 24


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def preset(name):
    p = json.load(open(os.path.join(root, "Resources", "Presets", name)))[0]
    rgb = np.array(p["RGBPoints"], float).reshape(-1, 4)
    alpha = np.array(p["Points"], float).reshape(-1, 4)
    return rgb, alpha, p.get("ScalarOpacityUnitDistance", 1.0)


def spiral(k):
    """NeuroGlow's rays: for an even K the upper half of a K-point Fibonacci spiral and the
    opposites of those points."""
    i = np.arange(k)
    z = 1.0 - (2.0 * i + 1.0) / k
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    golden = np.pi * (3.0 - np.sqrt(5.0))
    points = np.stack([r * np.cos(golden * i), r * np.sin(golden * i), z], axis=1)
    if k % 2 == 0:
        points = np.concatenate([points[: k // 2], -points[: k // 2]])
    return points


def sample(volume, affine, world):
    """Trilinear at world points (N, 3); zero beyond the last voxel centres."""
    ijk = (np.linalg.inv(affine) @ np.c_[world, np.ones(len(world))].T)[:3]
    inside = np.all((ijk >= 0) & (ijk <= (np.array(volume.shape[:3])[:, None] - 1)), axis=0)
    v = map_coordinates(volume, ijk, order=1, mode="nearest")
    return np.where(inside, v, 0.0)


def lao_at(tau, emission, affine, voxel):
    """AL and AE (RGB) at one voxel, exactly as docs/method.md writes the sums."""
    x = (affine @ np.r_[voxel, 1.0])[:3]
    d = (R - A) / S
    s = A + d * np.arange(S)
    dirs = spiral(K)
    points = x[None, None, :] + s[None, :, None] * dirs[:, None, :]  # K x S x 3
    flat = points.reshape(-1, 3)
    t = sample(tau, affine, flat).reshape(K, S)
    depth = np.concatenate([np.zeros((K, 1)), np.cumsum(d * t, axis=1)[:, :-1]], axis=1)
    trans = np.exp(-depth)
    al = trans.mean()
    ae = np.zeros(3)
    for c in range(3):
        e = sample(emission[..., c], affine, flat).reshape(K, S)
        ae[c] = (d * e * trans).sum(axis=1).mean()
    return al, ae


# The anatomy: a 40^3 block of Colin27 through cortex and scalp, on an oblique 1.2 x 1.0 x 1.5 mm grid.
t1 = np.asarray(nibabel.load(os.path.join(data, "ch2.nii.gz")).dataobj, np.float32)[30:70, 80:120, 100:140]
t1[:14, :14, :14] = 0.0  # a clear corner: AL must be exactly 1 at voxel (0, 0, 0) (R = 10 mm)
affine = np.eye(4)
affine[:3, :3] = rotation([1, 2, 3], 0.35) @ np.diag([1.2, 1.0, 1.5])
affine[:3, 3] = [-20.0, 5.0, 12.0]
t1_path = os.path.join(work, "t1.nii.gz")
nibabel.save(nibabel.Nifti1Image(t1, affine), t1_path)
rgb_t1, alpha_t1, unit = preset("T1Brain.json")
tau = -np.log1p(-np.minimum(np.interp(t1, alpha_t1[:, 0], alpha_t1[:, 1]), 1 - 1e-6)) / unit

# The activity: a blob on a 3.5 mm grid turned the other way, mapped by a non-identity matrix.
fmri_affine = np.eye(4)
fmri_affine[:3, :3] = rotation([0, 0, 1], -0.3) * 3.5
fmri_affine[:3, 3] = (affine @ np.r_[20, 20, 20, 1.0])[:3] - fmri_affine[:3, :3] @ np.array([6, 6, 6])
activity = np.zeros((12, 12, 12), np.float32)
ii, jj, kk = np.meshgrid(*[np.arange(12)] * 3, indexing="ij")
activity[:] = np.clip(0.95 - 0.12 * np.sqrt((ii - 6) ** 2 + (jj - 5) ** 2 + (kk - 6) ** 2), 0, 1)
act_path = os.path.join(work, "activity.nii.gz")
nibabel.save(nibabel.Nifti1Image(activity, fmri_affine), act_path)
xfm = np.eye(4)
xfm[:3, :3] = rotation([1, 0, 0], 0.1)
xfm[:3, 3] = [1.5, -2.0, 0.5]
xfm_path = os.path.join(work, "xfm.txt")
np.savetxt(xfm_path, xfm)
# cE on the T1 grid: activity at xfm^-1(world) through the emission preset (colour x opacity).
rgb_e, alpha_e, _ = preset("EmissionRamp.json")
grid = np.stack(np.meshgrid(*[np.arange(n) for n in t1.shape], indexing="ij"), -1).reshape(-1, 3)
world = (affine @ np.c_[grid, np.ones(len(grid))].T)[:3].T
fmri_world = (np.linalg.inv(xfm) @ np.c_[world, np.ones(len(world))].T)[:3].T
ijk = (np.linalg.inv(fmri_affine) @ np.c_[fmri_world, np.ones(len(world))].T)[:3]
inside = np.all((ijk >= 0) & (ijk <= 11), axis=0)
e = map_coordinates(activity, ijk, order=1, mode="nearest")
opacity = np.interp(e, alpha_e[:, 0], alpha_e[:, 1])
emission = np.stack([np.where(inside, np.interp(e, rgb_e[:, 0], rgb_e[:, c + 1]) * opacity, 0.0)
                     for c in range(3)], -1).reshape(t1.shape + (3,))


def run(method, *extra):
    al, ae = os.path.join(work, method + "_al.nii.gz"), os.path.join(work, method + "_ae.nii.gz")
    subprocess.run([neuroglow, "lao", "--volume", t1_path, "--rays", str(K), "--radius-mm", str(R),
                    "--offset-mm", str(A), "--steps", str(S), "--method", method, "--out", al,
                    "--activity", act_path, "--xfm", xfm_path, "--out-ae", ae] + list(extra),
                   check=True, capture_output=True)
    a = np.asarray(nibabel.load(ae).dataobj, np.float64)
    return np.asarray(nibabel.load(al).dataobj, np.float64), a.reshape(a.shape[:3] + (3,))


ref_al, ref_ae = run("reference")
fast_al, fast_ae = run("fast")
rng = np.random.default_rng(3)
voxels = [tuple(v) for v in rng.integers(0, 40, size=(120, 3))] + [(20 + d, 20, 20) for d in range(-4, 5)]
truth = [lao_at(tau, emission, affine, np.array(v, float)) for v in voxels]
np_al = np.array([t[0] for t in truth])
np_ae = np.array([t[1] for t in truth])
idx = tuple(np.array(voxels).T)
diff = np.abs(ref_al[idx] - np_al)
check("reference AL equals numpy's sums", diff.max() < 1e-4, "(max |diff| %.2e over %d voxels)" % (diff.max(), len(voxels)))
peak = np_ae.max()
check("the test's glow reaches the sampled voxels", peak > 0.05, "(peak AE %.3f)" % peak)
diff = np.abs(ref_ae[idx] - np_ae).max()
check("reference AE equals numpy's sums", diff < 1e-4 * max(1.0, peak), "(max |diff| %.2e, peak %.3f)" % (diff, peak))
mae = np.abs(fast_al[idx] - np_al).mean()
check("fast AL within its stated bound (mean |error| <= 0.015)", mae <= 0.015, "(mean %.4f, max %.3f)"
      % (mae, np.abs(fast_al[idx] - np_al).max()))
mae_e = np.abs(fast_ae[idx] - np_ae).mean()
check("fast AE close to numpy's (mean |error| <= 2% of the peak)", mae_e <= 0.02 * peak,
      "(mean %.4f of peak %.3f)" % (mae_e, peak))
check("AL is 1 in the clear corner", abs(fast_al[0, 0, 0] - 1) < 1e-6 and
      abs(ref_al[0, 0, 0] - 1) < 1e-12, "(fast %.7f)" % fast_al[0, 0, 0])
check("AL lies in [0, 1]", fast_al.min() >= 0 and fast_al.max() <= 1 + 1e-6, "(%.4f..%.6f)" % (fast_al.min(), fast_al.max()))

print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
