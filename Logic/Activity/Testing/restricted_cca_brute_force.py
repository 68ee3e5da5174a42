#!/usr/bin/python3
"""`neuroglow activity` (the default: restricted CCA on the five in-plane filters) against a
brute force that shares nothing with the C++ solver.

Why: the CLI finds Friman's restricted optimum by an exact best-first search over filter
subsets with pruning; a bug there (an inadmissible subset accepted, the best admissible one
pruned away, edge filters mishandled) gives a plausible-looking but wrong rho. The
restricted rho has a plain definition that needs no subsets at all: for spatial weights
w >= 0 (w <= 0 gives the same magnitude), the best correlation of the canonical signal Y w
with any combination of the temporal basis X is the cosine of the angle between the
detrended Y w and the span of the detrended X, i.e. sqrt(R^2) of regressing Y w on X, so

    rho_restricted = max over w >= 0 of  sqrt(w' A w / w' B w),
    A = Y' P_X Y,  B = Y' Y   (Y, X detrended; P_X the projector onto X's columns).

Here that maximum is found by a dense grid on the simplex (w summing to 1) followed by
bounded local optimisation (L-BFGS-B, many starts); the best value found is a lower bound
on the true maximum, and in practice equal to it. The CLI being exact, we require
    |rho_cli - rho_brute| < AGREE for every voxel, and rho_brute <= rho_cli + EXCESS.
The first catches a CLI that returns the unrestricted rho (too high) or a wrong subset (too
low); the second says the CLI never misses an admissible point the brute force can reach.

The synthetic run has pure noise, clean same-sign activations, and spatial patterns whose
unrestricted optimum has mixed-sign weights (checkerboard, stripes, random signed
amplitudes per voxel, some touching the slice edges), so the restriction is active in many
voxels; the script also requires that (otherwise it would not test the restriction). It
also plants voxels (interior and slice corners, where the five filters are linearly
dependent) whose unrestricted optimum is one-signed by construction, so the CLI must
return the full unrestricted rho there. Every voxel of the grid is compared.

Tolerances: AGREE = 1e-4 (the grid alone is only within about 2e-4 of the optimum, so the
refinement matters); the map is float32, so the measured differences are about 3e-8.

The window covers the whole run, so every voxel's series are the full run.
Usage: restricted_cca_brute_force.py NEUROGLOW
"""
import itertools
import os
import subprocess
import sys
import tempfile
import time

import nibabel
import numpy as np
from scipy.optimize import minimize

AGREE = 1e-4     # |rho_cli - rho_brute|, rho is dimensionless in 0..1
EXCESS = 1e-6    # how far the brute force may exceed the (exact) CLI: rounding only (the map
                 # is float32, about 6e-8 relative; measured excess 3e-8)
ACTIVE = 0.02    # restriction "active": restricted rho at least this below unrestricted
MIN_ACTIVE = 20  # voxels where it must be active for the test to mean anything

started = time.time()
neuroglow = sys.argv[1]
rng = np.random.default_rng(2003)

# ---- the synthetic run ---------------------------------------------------------------
# Grid 12 x 10 x 2 voxels of 3 x 3 x 4 mm, 48 volumes, TR 2 s, period 24 s: 4 cycles in
# the 96 s run. Baseline 1000 (arbitrary units) with white noise of sigma 10, so every
# voxel is inside the CLI's brain mask (first volume above 15% of its 98th percentile).
nx, ny, nz, n, tr, period = 12, 10, 2, 48, 2.0, 24.0
t = np.arange(n) * tr                     # s, volume a acquired at a x TR
omega = 2 * np.pi / period                # rad/s
data = 1000.0 + 10.0 * rng.standard_normal((nx, ny, nz, n))
ii, jj = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")

# Slice 0: a clean activation (one sign, phase-shifted). Even here the sample noise makes
# the unrestricted weights mixed in most voxels (see the planted voxels below), so the
# restriction mostly costs a little rho; it must still be the right rho.
data[1:5, 1:5, 0, :] += 10.0 * np.sin(omega * t - 0.7)
# Slice 0: a checkerboard, +s on even i+j, -s on odd. At a +s voxel the diagonal lines
# carry +s, the axial lines -s/3 and the low-pass 0, so the unrestricted optimum
# subtracts the axial lines; the restricted one cannot.
checker = np.where((ii + jj) % 2 == 0, 1.0, -1.0)
region = (ii >= 6) & (jj >= 1) & (jj <= 6)
data[:, :, 0, :] += (region * checker)[:, :, None] * 8.0 * np.cos(omega * t + 0.3)
# Slice 0: one voxel with the second harmonic only.
data[3, 7, 0, :] += 9.0 * np.cos(2 * omega * t)
# Slice 1: stripes alternating in sign along i, in the corner i = 0, j = 0 (slice edges,
# where missing neighbours repeat the centre): the 90-degree line carries +s, the others
# -s/3 or 0, again a mixed-sign unrestricted optimum.
stripes = np.where(ii % 2 == 0, 1.0, -1.0) * ((ii <= 4) & (jj <= 4))
data[:, :, 1, :] += stripes[:, :, None] * 8.0 * np.sin(omega * t + 1.1)
# Slice 1: random signed amplitudes and phases per voxel (both harmonics), reaching the
# edges i = nx - 1 and j = ny - 1: optima on faces of every size.
patch = (ii >= 6) & (jj >= 4)
amp1 = 9.0 * rng.standard_normal((nx, ny)) * patch
amp2 = 5.0 * rng.standard_normal((nx, ny)) * patch
phase = rng.uniform(0, 2 * np.pi, (nx, ny))
data[:, :, 1, :] += (amp1[:, :, None] * np.sin(omega * t + phase[:, :, None])
                     + amp2[:, :, None] * np.cos(2 * omega * t + phase[:, :, None]))
# Voxels where the restriction is inactive (the unrestricted optimum already has one sign),
# so that the CLI must also accept the full optimum, not only faces of it. With random
# noise that is rare: the five filters are strongly correlated (M M' has a condition number
# near 190, M the 5 x 9 filter kernels), and the sampling error of the noise covariance,
# about 1/sqrt(n) relative whatever the signal amplitude, flips the sign of some weight.
# So here the noise of a neighbourhood is made exactly white in the sample: orthonormal
# series, also orthogonal to [1, t] and the temporal basis. Then the unrestricted spatial
# weights are exactly (M M')^-1 M g for a signal pattern g on the neighbourhood, and a
# pattern g = M' w0 (a sum of the kernels with weights w0 > 0) has the optimum w0.
# Interior voxels: w0 = (1, 1, 1, 1, 1). Corners: only 4 distinct voxels (centre c and e, n,
# ne); the 5 filters are linearly dependent and their cone is
# {a c + b e + d n + f ne: b, d, f >= 0, a >= 2 (b + d + f)}; the voxel weights are g itself,
# so a centre 9x its three neighbours is strictly inside it.
kernels = np.zeros((5, 3, 3))              # kernels[filter, di + 1, dj + 1]
kernels[0] = np.outer([1, 2, 1], [1, 2, 1]) / 16
kernels[1][:, 1] = 1 / 3                   # along i
kernels[2][[0, 1, 2], [0, 1, 2]] = 1 / 3   # i = j
kernels[3][1, :] = 1 / 3                   # along j
kernels[4][[2, 1, 0], [0, 1, 2]] = 1 / 3   # anti-diagonal
nuisance = np.column_stack([np.ones(n), t, np.sin(omega * t), np.sin(2 * omega * t),
                            np.cos(omega * t), np.cos(2 * omega * t)])


def plant(voxels, amplitudes, signal):
    """Baseline 1000 + amplitude x signal + noise of sigma 10 that is exactly white in
    the sample (each series orthogonal to the others, to [1, t] and to the basis)."""
    raw = rng.standard_normal((n, len(voxels)))
    raw -= nuisance @ np.linalg.lstsq(nuisance, raw, rcond=None)[0]
    white = np.linalg.qr(raw)[0] * 10.0 * np.sqrt(n)   # sum of squares / n = 100
    for (vi, vj, vk), amplitude, noise in zip(voxels, amplitudes, white.T):
        data[vi, vj, vk, :] = 1000.0 + amplitude * signal + noise


matched = kernels.sum(axis=0)              # g = M' (1, 1, 1, 1, 1)
for ci, cj, ck in [(8, 8, 0), (3, 7, 1), (8, 1, 1)]:
    plant([(ci + a, cj + b, ck) for a in (-1, 0, 1) for b in (-1, 0, 1)],
          [8.0 * matched[a + 1, b + 1] for a in (-1, 0, 1) for b in (-1, 0, 1)],
          np.sin(omega * t + 0.5))
for ci, cj, ck in [(0, ny - 1, 0), (nx - 1, ny - 1, 0), (0, ny - 1, 1), (nx - 1, 0, 1)]:
    di, dj = (1 if ci == 0 else -1), (1 if cj == 0 else -1)
    plant([(ci, cj, ck), (ci + di, cj, ck), (ci, cj + dj, ck), (ci + di, cj + dj, ck)],
          [9.0, 1.0, 1.0, 1.0], 2.0 * np.sin(omega * t - 0.2))
inactive_expected = [(8, 8, 0), (3, 7, 1), (8, 1, 1), (0, ny - 1, 0), (nx - 1, ny - 1, 0),
                     (0, ny - 1, 1), (nx - 1, 0, 1)]

work = tempfile.mkdtemp()
run = os.path.join(work, "run.nii.gz")
image = nibabel.Nifti1Image(data.astype(np.float32), np.diag([3.0, 3.0, 4.0, 1.0]))
image.header.set_xyzt_units("mm", "sec")
image.header["pixdim"][4] = tr
nibabel.save(image, run)
# The CLI sees float32; the reference must use the same rounded values.
data = np.asarray(nibabel.load(run).dataobj, dtype=np.float64)


def cli_map(extra):
    out = os.path.join(work, "map%d.nii.gz" % len(extra))
    subprocess.run([neuroglow, "activity", run, "--period", str(period), "--window", str(n * tr),
                    "--out", out] + extra, check=True, capture_output=True)
    return np.abs(np.asarray(nibabel.load(out).dataobj, dtype=np.float64))


cli_restricted = cli_map([])
cli_unrestricted = cli_map(["--unrestricted"])

# ---- the five spatial filters, written from their definition ---------------------------
# In the i-j plane of each slice; a neighbour that falls off the slice is replaced by the
# centre voxel itself (not by the nearest edge voxel).


def neighbour(v, di, dj):
    """v[i + di, j + dj, ...] where that is on the slice, else v[i, j, ...]."""
    out = v.copy()
    src_i = slice(max(di, 0), nx + min(di, 0))
    dst_i = slice(max(-di, 0), nx + min(-di, 0))
    src_j = slice(max(dj, 0), ny + min(dj, 0))
    dst_j = slice(max(-dj, 0), ny + min(-dj, 0))
    out[dst_i, dst_j] = v[src_i, src_j]
    return out


nb = {(di, dj): neighbour(data, di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1)}
edges = nb[1, 0] + nb[-1, 0] + nb[0, 1] + nb[0, -1]
corners = nb[1, 1] + nb[-1, 1] + nb[1, -1] + nb[-1, -1]
filtered = np.stack([
    (4 * nb[0, 0] + 2 * edges + corners) / 16,       # binomial low-pass [1 2 1]x[1 2 1]/16
    (nb[-1, 0] + nb[0, 0] + nb[1, 0]) / 3,           # line along i (0 degrees)
    (nb[-1, -1] + nb[0, 0] + nb[1, 1]) / 3,          # diagonal i = j (45 degrees)
    (nb[0, -1] + nb[0, 0] + nb[0, 1]) / 3,           # line along j (90 degrees)
    (nb[1, -1] + nb[0, 0] + nb[-1, 1]) / 3,          # anti-diagonal (135 degrees)
], axis=-1)                                           # (nx, ny, nz, n, 5)

# ---- detrending and the quadratic forms ------------------------------------------------
trend = np.column_stack([np.ones(n), t])
detrend = np.eye(n) - trend @ np.linalg.pinv(trend)          # removes mean and slope
basis = np.column_stack([np.sin(omega * t), np.sin(2 * omega * t),
                         np.cos(omega * t), np.cos(2 * omega * t)])
qx = np.linalg.qr(detrend @ basis)[0]                         # orthonormal basis of X


def restricted_brute_force(a, b, starts):
    """The largest w'Aw / w'Bw over w >= 0 that L-BFGS-B reaches from `starts`, and its w."""
    def negative_quotient(w):
        num, den = w @ a @ w, w @ b @ w
        if den <= 1e-14:      # only near w = 0: no non-negative mix of the filters is flat
            return 0.0, np.zeros_like(w)
        q = num / den
        return -q, -2 * (a @ w - q * (b @ w)) / den
    best, best_w = -np.inf, None
    for w0 in starts:
        r = minimize(negative_quotient, w0, jac=True, method="L-BFGS-B", bounds=[(0, 1)] * 5,
                     options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 500})
        if -r.fun > best:
            best, best_w = -r.fun, r.x
    return best, best_w


# Dense simplex grid: every w with entries k/m, sum 1 (stars and bars), m = 24: 20475
# points, spacing 1/24, including every face (zeros) and vertex (single filters).
m = 24
grid = np.array([np.diff((-1,) + bars + (m + 4,)) - 1
                 for bars in itertools.combinations(range(m + 4), 4)], dtype=float) / m

worst = 0.0
worst_excess = -np.inf
worst_at = None
refinement_gain = 0.0
active = 0
support_sizes = np.zeros(6, dtype=int)
unrestricted_worst = 0.0
unrestricted_map_fails = 0
above_unrestricted = 0
inactive = []
for k in range(nz):
    for j in range(ny):
        for i in range(nx):
            y = detrend @ filtered[i, j, k]                     # n x 5, detrended
            # Scale each filter to unit variance: a positive diagonal scaling keeps the
            # orthant, so it only improves the conditioning of the search.
            scale = 1 / np.sqrt(np.sum(y * y, axis=0))
            y = y * scale
            py = qx.T @ y
            a, b = py.T @ py, y.T @ y
            # Unrestricted reference: the top singular value of Qx' Qy with Qy an orthonormal
            # basis of Y's column space (at a corner the five filters span only four dims).
            u, s, _ = np.linalg.svd(y, full_matrices=False)
            rho_unrestricted = np.linalg.svd(qx.T @ u[:, s > 1e-7 * s[0]], compute_uv=False)[0]

            quotient = np.einsum("pi,ij,pj->p", grid, a, grid) / np.einsum("pi,ij,pj->p", grid, b, grid)
            order = np.argsort(quotient)[::-1]
            # Starts: the 8 best grid points, the centroid and 8 random points of the simplex.
            starts = list(grid[order[:8]]) + [np.full(5, 0.2)] + list(rng.dirichlet(np.ones(5), 8))
            refined, w_best = restricted_brute_force(a, b, starts)
            if quotient[order[0]] > refined:
                w_best = grid[order[0]]
            q_best = max(quotient[order[0]], refined)
            rho_brute = np.sqrt(max(q_best, 0.0))
            refinement_gain = max(refinement_gain, rho_brute - np.sqrt(max(quotient[order[0]], 0.0)))

            rho_cli = cli_restricted[i, j, k]
            diff = abs(rho_cli - rho_brute)
            if diff > worst:
                worst, worst_at = diff, (i, j, k, rho_cli, rho_brute)
            worst_excess = max(worst_excess, rho_brute - rho_cli)
            unrestricted_worst = max(unrestricted_worst, abs(cli_unrestricted[i, j, k] - rho_unrestricted))
            if rho_brute > rho_unrestricted + EXCESS:   # impossible unless the harness is wrong
                above_unrestricted += 1
            if rho_unrestricted - rho_brute > ACTIVE:
                active += 1
            if rho_unrestricted - rho_brute < 1e-6:
                inactive.append((i, j, k))
            if abs(cli_unrestricted[i, j, k] - rho_brute) >= AGREE:
                unrestricted_map_fails += 1
            # Support of the best admissible weights: how many filters the optimum uses.
            support_sizes[np.sum(w_best > 1e-4 * w_best.max())] += 1

results = []


def check(what, ok, detail=""):
    results.append(ok)
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


voxels = nx * ny * nz
detail = "(worst |diff| %.2e" % worst
if worst_at:
    detail += " at voxel (%d, %d, %d): cli %.6f, brute %.6f" % worst_at
check("restricted rho equals the brute force over w >= 0 at all %d voxels" % voxels, worst < AGREE,
      detail + ")")
check("the brute force never beats the CLI", worst_excess <= EXCESS,
      "(max brute - cli %.2e)" % worst_excess)
check("the restriction is active (restricted rho >= %.2f below unrestricted) at >= %d voxels"
      % (ACTIVE, MIN_ACTIVE), active >= MIN_ACTIVE, "(%d voxels)" % active)
check("the restriction is inactive (restricted = unrestricted rho) at the %d planted voxels"
      % len(inactive_expected), set(inactive_expected) <= set(inactive),
      "(%d voxels in all)" % len(inactive))
check("the brute force never exceeds the unrestricted rho (SVD)", above_unrestricted == 0,
      "(%d voxels above)" % above_unrestricted)
check("--unrestricted equals the SVD reference", unrestricted_worst < 1e-5,
      "(max diff %.2e)" % unrestricted_worst)
check("the comparison rejects the unrestricted map", unrestricted_map_fails >= MIN_ACTIVE,
      "(it would fail at %d voxels)" % unrestricted_map_fails)
check("the optimum is on a proper face (2..4 filters) somewhere", support_sizes[2:5].sum() > 0,
      "(voxels by filters used 1..5: %s)" % list(support_sizes[1:]))
print("refinement gained up to %.2e in rho over the grid; %.1f s"
      % (refinement_gain, time.time() - started))
print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
