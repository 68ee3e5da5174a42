#!/usr/bin/python3
"""`neuroglow activity --unrestricted` against independent CCA implementations: the five
spatial filters rebuilt here in numpy, mean and linear drift removed, and the first
canonical correlation computed (1) by scikit-learn's CCA and (2) by the SVD of the
product of orthonormal bases (Bjorck-Golub). The window covers the whole run, so every voxel sees the same data.
Usage: cca_vs_sklearn.py NEUROGLOW
"""
import os
import subprocess
import sys
import tempfile

import nibabel
import numpy as np
from sklearn.cross_decomposition import CCA

neuroglow = sys.argv[1]
rng = np.random.default_rng(4)
nx, ny, nz, n, tr, period = 10, 9, 2, 36, 2.0, 24.0
t = np.arange(n) * tr
w = 2 * np.pi / period
data = 1000 + 10 * rng.standard_normal((nx, ny, nz, n))
data[3:6, 2:7, :, :] += 12 * np.sin(w * t - 1.0)      # periodic, phase-shifted
data[7, 4, 1, :] += 8 * np.cos(2 * w * t)            # second harmonic, one voxel
work = tempfile.mkdtemp()
run = os.path.join(work, "run.nii.gz")
image = nibabel.Nifti1Image(data.astype(np.float32), np.diag([3.0, 3.0, 4.0, 1.0]))
image.header.set_xyzt_units("mm", "sec")
image.header["pixdim"][4] = tr
nibabel.save(image, run)

results = []


def check(what, ok, detail=""):
    results.append(ok)
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def filters(v, i, j):
    # 3x3 in-plane neighbourhood; beyond the slice edge, the centre repeats.
    def at(di, dj):
        a, b = i + di, j + dj
        return v[i, j] if a < 0 or b < 0 or a >= v.shape[0] or b >= v.shape[1] else v[a, b]
    c = v[i, j]
    iso = (4 * c + 2 * (at(1, 0) + at(-1, 0) + at(0, 1) + at(0, -1))
           + at(1, 1) + at(-1, 1) + at(1, -1) + at(-1, -1)) / 16
    return [iso, (at(-1, 0) + c + at(1, 0)) / 3, (at(-1, -1) + c + at(1, 1)) / 3,
            (at(0, -1) + c + at(0, 1)) / 3, (at(1, -1) + c + at(-1, 1)) / 3]


drift = np.column_stack([np.ones(n), t])
residual = np.eye(n) - drift @ np.linalg.pinv(drift)
x = residual @ np.column_stack([np.sin(w * t), np.sin(2 * w * t), np.cos(w * t), np.cos(2 * w * t)])

for variant, flags in [("five filters", []), ("voxel alone", ["--no-spatial-filters"])]:
    out = os.path.join(work, "map.nii.gz")
    subprocess.run([neuroglow, "activity", run, "--period", str(period), "--window", str(n * tr),
                    "--unrestricted", "--out", out] + flags, check=True, capture_output=True)
    ours = np.abs(nibabel.load(out).get_fdata())
    worst_eig = worst_sk = 0.0
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                series = np.array([filters(data[:, :, k, s], i, j) for s in range(n)])
                if variant == "voxel alone":
                    series = series[:, [0]] * 0 + data[i, j, k, :, None]
                y = residual @ series
                # Bjorck-Golub: rho = top singular value of Qx' Qy, with Qy an orthonormal
                # basis of y's column space (at slice edges some filters coincide).
                qx = np.linalg.qr(x)[0]
                uy, sy, _ = np.linalg.svd(y, full_matrices=False)
                qy = uy[:, sy > 1e-5 * sy[0]]
                rho_ref = np.linalg.svd(qx.T @ qy, compute_uv=False)[0]
                worst_eig = max(worst_eig, abs(ours[i, j, k] - rho_ref))
                interior = 0 < i < nx - 1 and 0 < j < ny - 1
                if interior and (i + j + k) % 5 == 0:  # scikit-learn is iterative and slow
                    cca = CCA(n_components=1, scale=False, max_iter=20000, tol=1e-12)
                    u, v = cca.fit_transform(x, y)
                    rho_sk = abs(np.corrcoef(u[:, 0], v[:, 0])[0, 1])
                    worst_sk = max(worst_sk, abs(ours[i, j, k] - rho_sk))
    check("%s: rho equals the SVD (Bjorck-Golub) reference" % variant, worst_eig < 1e-5, "(max diff %.2e)" % worst_eig)
    check("%s: rho equals scikit-learn's CCA" % variant, worst_sk < 1e-3, "(max diff %.2e)" % worst_sk)
    if variant == "five filters":
        check("the periodic block stands out", ours[4, 4, 0] > 0.9 and np.median(ours) < 0.75,
              "(%.2f inside, median %.2f)" % (ours[4, 4, 0], np.median(ours)))

print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
