#!/usr/bin/python3
"""Calibration of the p-values of `neuroglow activity` on null data (no task).

What it measures: the false-positive rate (FPR), the share of brain voxels whose p-value
(`--pvalue`, two-sided) is below the nominal level, at nominal 0.05 and 0.001 and along a
curve of nominal p from 1e-4 to 0.5, for the restricted CCA with the five spatial filters
(`--method cca`, the default) and the GLM (`--method glm`). A calibrated test has
FPR = nominal; the target is FPR within +/-20 % of nominal at 0.05 and 0.001.

Null data:
 (a) the real resting runs fmri1.nii.gz and fmri2.nii.gz (nitime; 40 volumes, TR 1.35 s),
     analysed at a fictitious 40 s period, with the whole run (54 s) as the window and with
     the live 80 s window (final map). Extra rows: a 40 s window (the only one that slides
     on a 54 s run) and the runs without their incomplete first volume.
 (b) simulations: a noise-free EPI-like base (`neuroglow simulate --labels "" --snr 1e12`,
     Colin27 sampled on the 64x64x22 slab, no motion, no drift) plus per-voxel noise with a
     known temporal structure (white, AR(1) 0.3, AR(2) 0.4/0.2, pink 1/f), smoothed in space
     with a 3D Gaussian of FWHM 1 voxel, marginal sigma = mean brain signal / 100; 120
     volumes at TR 2 s, analysed at period 40 s with the 80 s window (final map) and with
     the whole run (240 s) as the window; several seeds per noise model.
Every brain voxel counts: the mask is ours (the base, or the time mean of a real run, above
15 % of its 98th percentile, the CLI's rule), and voxels the CLI left at p = 1 inside it
count as negatives. The FPR of the voxels the CLI tested (p < 1) is reported next to it.
Intervals: Clopper-Pearson 95 % on the pooled voxel count (voxels treated as independent,
which the spatial smoothing and the CCA's 3x3 filters make optimistic) and, for the
simulations, a t interval over the per-seed FPRs (honest about spatial correlation).
Diagnostics: the CLI's AR(1) estimate and Neff against the noise's true lag-1
autocorrelation; the variance of the GLM's t map (1 when Neff is right); the "voxel alone"
and "unrestricted" CCA variants, which separate the temporal correction from the
degrees-of-freedom rule for the spatial filters; the noise power at the task frequency
relative to white noise, against what the CLI's Neff assumes.

Usage: run_benchmark.py [--quick] [--out DIR]
  NEUROGLOW       the binary (default: build/Logic/CLI/neuroglow in this repository)
  NEUROGLOW_DATA  the data cache (default ~/.cache/neuroglow/data)
  NEUROGLOW_BENCH_WORK  a folder to keep the generated runs in (default: a temporary one)
Writes results.md, results.json, fpr_vs_nominal.png and printed.log into DIR (default: this
folder for the full form, a temporary folder for --quick, so a quick run never overwrites
the committed results).
"""
import datetime
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import nibabel  # noqa: E402
import numpy as np  # noqa: E402
from scipy import ndimage, stats  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
NEUROGLOW = os.environ.get("NEUROGLOW", os.path.join(ROOT, "build", "Logic", "CLI", "neuroglow"))
DATA = os.environ.get("NEUROGLOW_DATA", os.path.expanduser("~/.cache/neuroglow/data"))
QUICK = "--quick" in sys.argv
KEEP = bool(os.environ.get("NEUROGLOW_BENCH_WORK"))
WORK = os.environ.get("NEUROGLOW_BENCH_WORK") or tempfile.mkdtemp(prefix="neuroglow-calibration-bench-")
os.makedirs(WORK, exist_ok=True)
OUT = sys.argv[sys.argv.index("--out") + 1] if "--out" in sys.argv else (os.path.join(WORK, "results") if QUICK else HERE)
os.makedirs(OUT, exist_ok=True)


class Tee:
    """stdout to the terminal and to printed.log, so the log is exactly what the run printed."""

    def __init__(self, path):
        self.file = open(path, "w")
        self.stdout = sys.stdout

    def write(self, text):
        self.stdout.write(text)
        self.file.write(text)

    def flush(self):
        self.stdout.flush()
        self.file.flush()


sys.stdout = Tee(os.path.join(OUT, "printed.log"))
STARTED = time.monotonic()

NOMINAL = (0.05, 0.001)
BAND = 0.2                                   # target: FPR within +/-20 % of nominal
CURVE = np.geomspace(1e-4, 0.5, 41)          # nominal p levels of the curve
PERIOD_S = 40.0                              # fictitious task + rest period, s
MASK_FRACTION = 0.15                         # the CLI's brain mask: > 15 % of the 98th percentile

METHODS = {"CCA restricted (5 filters)": ["--method", "cca"], "GLM": ["--method", "glm"]}
# Variants that isolate a cause: the voxel alone (p = 1, one canonical correlation: Bartlett
# is then a test of the temporal correction only) and all five filters without the sign
# restriction (no subset selection, df always 4 x 5).
DIAGNOSTIC_METHODS = {"CCA voxel alone": ["--method", "cca", "--no-spatial-filters"],
                      "CCA unrestricted (5 filters)": ["--method", "cca", "--unrestricted"]}

# Simulation settings.
SIM_VOLUMES = 120                            # 240 s at TR 2 s: six periods
SIM_TR = 2.0                                 # s
SIM_SNR = 100.0                              # mean brain signal / marginal noise sigma (the simulator's default)
FWHM_VOXELS = 1.0                            # spatial smoothness of the noise, voxels (3.75 mm)
SEEDS = [1] if QUICK else list(range(1, 7))   # 6 x ~45,800 voxels: ~275 expected at p < 0.001
DIAGNOSTIC_SEEDS = SEEDS[:1] if QUICK else SEEDS[:3]
# AR(2): phi1 = 0.4, phi2 = 0.2 gives lag-1 autocorrelation 0.5 and lag-2 0.4 at TR 2 s:
# lag-1 at the upper end of what grey matter shows at TR 2-3 s (0.2-0.5), and an
# autocorrelation that decays more slowly than an AR(1) with the same lag 1 (0.4 > 0.5^2),
# the "long memory" real fMRI noise has and an AR(1) model misses.
AR2 = (0.4, 0.2)
AR1 = 0.3                                    # the simulator's default coefficient
PINK_LENGTH = 8                              # pink noise generated over 8x the run, then cut: its slowest
                                             # component has a period of 8 runs (32 min), not the run itself
NOISE_MODELS = ["white", "AR(1) 0.3", "AR(2) 0.4/0.2", "pink 1/f"]
WINDOWS_SIM = [("80 s window (final map)", 80.0), ("whole run (240 s)", SIM_VOLUMES * SIM_TR)]


def machine():
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            model = re.search(r"model name\s*:\s*(.*)", f.read()).group(1).strip()
    except (OSError, AttributeError):
        pass
    return {"cpu": model, "cores": os.cpu_count(), "platform": platform.platform(),
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")}


def cli_mask(volume):
    """The CLI's brain-mask rule applied to `volume`: above 15 % of the element at rank
    n * 98 / 100 (the CLI uses nth_element there, not an interpolated percentile)."""
    flat = volume.ravel()
    rank = flat.size * 98 // 100
    threshold = MASK_FRACTION * np.partition(flat, rank)[rank]
    return np.isfinite(volume) & (volume > threshold)


def analyse(run, tr, window, flags):
    """One `neuroglow activity` run; returns the p map, the value map and what it printed."""
    stem = os.path.join(WORK, "a-%d" % time.monotonic_ns())
    command = [NEUROGLOW, "activity", run, "--tr", repr(tr), "--period", repr(PERIOD_S), "--window", repr(window),
               "--out", stem + "-value.nii.gz", "--pvalue", stem + "-p.nii.gz"] + flags
    printed = subprocess.run(command, check=True, capture_output=True, text=True).stdout.strip()
    p = np.asarray(nibabel.load(stem + "-p.nii.gz").dataobj, dtype=np.float64)
    value = np.asarray(nibabel.load(stem + "-value.nii.gz").dataobj, dtype=np.float64)
    os.remove(stem + "-p.nii.gz")
    os.remove(stem + "-value.nii.gz")
    neff = re.search(r"Neff ([-0-9.e+]+) \(noise AR1 ([-0-9.e+]+)\)", printed)
    sizes = re.search(r"activity: (\d+) volumes, window (\d+) volumes", printed)
    # The window holds min(run, window) volumes at the final map.
    samples = min(int(sizes.group(1)), int(sizes.group(2)))
    return p, value, dict(printed=printed, neff=float(neff.group(1)), noise_ar1=float(neff.group(2)),
                          window_volumes=int(sizes.group(2)), samples=samples)


def tally(p, value, mask, method, info):
    """Counts of p below each nominal level over our mask (p = 1 voxels included)."""
    inside = p[mask]
    tested = inside < 1.0
    row = dict(voxels=int(mask.sum()), tested=int(tested.sum()), untested_in_mask=int((~tested).sum()),
               counts={str(a): int(np.sum(inside < a)) for a in NOMINAL},
               curve=[int(np.sum(inside < a)) for a in CURVE],
               tested_counts={str(a): int(np.sum(inside[tested] < a)) for a in NOMINAL}, **info)
    if method.startswith("GLM"):
        # t from a calibrated GLM has variance dof / (dof - 2); the ratio says how far the
        # Neff the CLI used is from the one the noise needs (Neff needed ~ Neff / ratio).
        dof = info["neff"] - 3.0
        t = value[mask][tested]
        row["t_variance_ratio"] = float(np.var(t) / (dof / (dof - 2.0)))
        # The same t against Student's t with N - 3 dof (the window's samples): the residual
        # variance comes from all N samples, so its precision is not that of Neff; this
        # separates the tail (dof) from the scale (Neff) of the CLI's GLM p-values.
        p_window = 2 * stats.t.sf(np.abs(value[mask]), info["samples"] - 3.0)
        p_window[~tested] = 1.0
        row["counts_t_window_dof"] = {str(a): int(np.sum(p_window < a)) for a in NOMINAL}
    return row


def interval(k, n):
    """Clopper-Pearson 95 % interval of a binomial share k / n."""
    if n == 0:
        return (float("nan"), float("nan"))
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    return (float(ci.low), float(ci.high))


def verdict(fpr, low, high, nominal):
    """Against the +/-20 % band: met, or missed by how much (ratio to nominal)."""
    lo_band, hi_band = (1 - BAND) * nominal, (1 + BAND) * nominal
    ratio = fpr / nominal
    if lo_band <= fpr <= hi_band:
        return "met (%.2fx)" % ratio
    if fpr > hi_band:
        text = "missed: %.2fx (+%.0f %% past the band)" % (ratio, 100 * (fpr / hi_band - 1))
    else:
        text = "missed: %.2fx, conservative (-%.0f %% past the band)" % (ratio, 100 * (1 - fpr / lo_band))
    text += "; CI outside" if high < lo_band or low > hi_band else "; CI overlaps the band"
    return text


def summarise(rows, label, seeds):
    """Pool voxel counts over the rows of one cell (runs or seeds); with `seeds`, also a t
    interval over the per-seed FPRs."""
    n = sum(r["voxels"] for r in rows)
    n_tested = sum(r["tested"] for r in rows)
    out = dict(label=label, runs=len(rows), voxels=n, tested=n_tested,
               untested_in_mask=sum(r["untested_in_mask"] for r in rows),
               curve_fpr=[sum(r["curve"][i] for r in rows) / n for i in range(len(CURVE))],
               noise_ar1=[r["noise_ar1"] for r in rows], neff=[r["neff"] for r in rows], at={})
    for a in NOMINAL:
        k = sum(r["counts"][str(a)] for r in rows)
        low, high = interval(k, n)
        cell = dict(count=k, fpr=k / n, ci95=[low, high], ratio=k / n / a, verdict=verdict(k / n, low, high, a),
                    fpr_tested=sum(r["tested_counts"][str(a)] for r in rows) / max(1, n_tested))
        if seeds and len(rows) > 1:
            per_seed = np.array([r["counts"][str(a)] / r["voxels"] for r in rows])
            half = stats.t.ppf(0.975, len(rows) - 1) * per_seed.std(ddof=1) / np.sqrt(len(rows))
            cell["seed_ci95"] = [float(per_seed.mean() - half), float(per_seed.mean() + half)]
        out["at"][str(a)] = cell
    if all("t_variance_ratio" in r for r in rows):
        out["t_variance_ratio"] = float(np.mean([r["t_variance_ratio"] for r in rows]))
        out["fpr_t_window_dof"] = {str(a): sum(r["counts_t_window_dof"][str(a)] for r in rows) / n for a in NOMINAL}
    out["assumed_inflation"] = float(np.mean([r["samples"] / r["neff"] for r in rows]))  # N / Neff
    return out


def detrended(series, t):
    """Series (voxels x time) minus their least-squares fit on [1, t], as the CLI detrends."""
    design = np.column_stack([np.ones_like(t), t])
    coefficients, *_ = np.linalg.lstsq(design, series.T, rcond=None)
    return series - (design @ coefficients).T


def band_power(series, t):
    """Noise power at the task frequency relative to white noise of the same variance.

    Per voxel: the share of the detrended variance explained by [sin wt, cos wt] (the
    fundamental) and by the CCA's four regressors (w and 2w), each divided by its
    expectation under white noise, k / (N - 2); averaged over voxels. 1 for white noise;
    the CLI assumes N / Neff (its AR(1) inflation); a larger value means its p-values
    are too small."""
    w = 2 * np.pi / PERIOD_S
    y = detrended(series, t)
    out = {}
    for name, basis in (("fundamental", [np.sin(w * t), np.cos(w * t)]),
                        ("cca4", [np.sin(w * t), np.sin(2 * w * t), np.cos(w * t), np.cos(2 * w * t)])):
        x = detrended(np.array(basis), t).T
        coefficients, *_ = np.linalg.lstsq(x, y.T, rcond=None)
        explained = np.sum((x @ coefficients) ** 2, axis=0) / np.maximum(np.sum(y ** 2, axis=1), 1e-300)
        out[name] = float(np.mean(explained) / (x.shape[1] / (len(t) - 2)))
    return out


def lag1(series, t):
    """Median lag-1 autocorrelation of the detrended series (the CLI's estimator)."""
    y = detrended(series, t)
    return float(np.median(np.sum(y[:, 1:] * y[:, :-1], axis=1) / np.maximum(np.sum(y * y, axis=1), 1e-300)))


def binomial_lowpass(volume4d):
    """The CLI's binomial 3x3 in-plane low-pass ((4 c + 2 edges + corners) / 16), edges
    repeating the nearest voxel: to compare the filtered series' autocorrelation with the raw."""
    kernel = np.array([[1, 2, 1], [2, 4, 2], [1, 2, 1]], dtype=float) / 16.0
    return ndimage.convolve(volume4d, kernel[:, :, None, None], mode="nearest")


results = {"machine": machine(), "neuroglow": NEUROGLOW, "quick": QUICK, "nominal": list(NOMINAL),
           "band": BAND, "curve_nominal": CURVE.tolist(), "period_s": PERIOD_S, "real": [], "simulated": [],
           "summary": [], "diagnostics": {}}
print("calibration benchmark: %s; %s, %d cores; %s" % (NEUROGLOW, results["machine"]["cpu"],
                                                        results["machine"]["cores"], results["machine"]["date"]))
print("%s" % subprocess.run([NEUROGLOW, "--version"], capture_output=True, text=True).stdout.strip())

# ---------------------------------------------------------------------------------------
# (a) Real resting data.
REAL_TR = 1.35  # s; nitime's resting runs (the header carries it, given anyway)
real_cells = {}
real_diagnostics = {}
for name in ("fmri1.nii.gz", "fmri2.nii.gz"):
    image = nibabel.load(os.path.join(DATA, name))
    data = np.asarray(image.dataobj, dtype=np.float64)
    frames = data.shape[3]
    mean = data.mean(axis=3)
    mask = cli_mask(mean)                 # our mask: the time mean, the CLI's rule
    first_mask = cli_mask(data[..., 0])   # what the CLI will use (volume 0)
    zeros0 = int(np.sum(data[..., 0] == 0))
    print("%s: %d volumes, %d voxels in our mask (time mean), %d in the CLI's (volume 0, which has %d zero voxels)"
          % (name, frames, mask.sum(), first_mask.sum(), zeros0))
    # The same run without volume 0 (incomplete in these files): an extra row only.
    trimmed = os.path.join(WORK, name.replace(".nii.gz", "-from1.nii"))
    header = image.header.copy()
    nibabel.save(nibabel.Nifti1Image(data[..., 1:].astype(np.float32), image.affine, header), trimmed)
    runs = [("as recorded", os.path.join(DATA, name), frames),
            ("without volume 0 (extra)", trimmed, frames - 1)]
    # Spectral and autocorrelation diagnostics over the voxels the CLI analyses, raw and
    # through the CLI's binomial filter (the spatially coherent part of real noise survives it).
    t = np.arange(frames) * REAL_TR
    raw = data[first_mask]
    smooth = binomial_lowpass(data)[first_mask]
    real_diagnostics[name] = dict(lag1_raw=lag1(raw, t), lag1_lowpass=lag1(smooth, t),
                                  power_raw=band_power(raw, t), power_lowpass=band_power(smooth, t))
    d = real_diagnostics[name]
    print("  noise at the task frequency / white: raw %.2f (4 regressors %.2f), binomial low-pass %.2f (%.2f);"
          " lag-1 raw %.3f, low-pass %.3f"
          % (d["power_raw"]["fundamental"], d["power_raw"]["cca4"], d["power_lowpass"]["fundamental"],
             d["power_lowpass"]["cca4"], d["lag1_raw"], d["lag1_lowpass"]))
    for run_label, path, n in runs:
        windows = [("whole run (%g s)" % (n * REAL_TR), n * REAL_TR), ("80 s window (final map)", 80.0)]
        if run_label == "as recorded":
            windows.append(("40 s window (extra; slides)", 40.0))
        else:
            windows = windows[:1]
        for window_label, window in windows:
            methods = dict(METHODS)
            if run_label == "as recorded" and window_label.startswith("whole"):
                methods.update(DIAGNOSTIC_METHODS)
            for method, flags in methods.items():
                p, value, info = analyse(path, REAL_TR, window, flags)
                row = dict(run=name, variant=run_label, window=window_label, window_s=window, method=method,
                           **tally(p, value, mask, method, info))
                results["real"].append(row)
                real_cells.setdefault((run_label, window_label, method), []).append(row)
                print("  %-26s %-26s %-28s %4d voxels (%4d tested)  p<0.05: %4d = %.4f  p<0.001: %3d = %.4f"
                      "  Neff %.1f (AR1 %.3f)%s"
                      % (run_label, window_label, method, row["voxels"], row["tested"], row["counts"]["0.05"],
                         row["counts"]["0.05"] / row["voxels"], row["counts"]["0.001"],
                         row["counts"]["0.001"] / row["voxels"], info["neff"], info["noise_ar1"],
                         "  var(t)/nominal %.2f" % row["t_variance_ratio"] if "t_variance_ratio" in row else ""),
                      flush=True)
                if window_label.startswith("80 s") and run_label == "as recorded":
                    # The run is 54 s, shorter than the window: the final map is the whole run.
                    same = [r for r in real_cells[(run_label, windows[0][0], method)] if r["run"] == name][0]
                    row["identical_to_whole_run"] = same["counts"] == row["counts"] and same["curve"] == row["curve"]
results["diagnostics"]["real"] = real_diagnostics
for (run_label, window_label, method), rows in real_cells.items():
    label = "real resting (fmri1 + fmri2), %s" % run_label
    s = summarise(rows, label, seeds=False)
    s.update(dataset="real", variant=run_label, window=window_label, method=method)
    results["summary"].append(s)

# ---------------------------------------------------------------------------------------
# (b) Simulated null runs.
base_dir = os.path.join(WORK, "base")
if not os.path.exists(os.path.join(base_dir, "run.nii.gz")):
    # SNR 1e12: noise sigma ~1e-9 of the signal, i.e. the simulator's noise-free EPI contrast.
    subprocess.run([NEUROGLOW, "simulate", "--t1", os.path.join(DATA, "ch2.nii.gz"),
                    "--atlas", os.path.join(DATA, "aal.nii.gz"), "--labels", "", "--out", base_dir,
                    "--volumes", "2", "--tr", repr(SIM_TR), "--snr", "1e12", "--drift", "0",
                    "--motion-mm", "0", "--motion-deg", "0", "--ar", "0", "--quiet"], check=True, capture_output=True)
base_image = nibabel.load(os.path.join(base_dir, "run.nii.gz"))
base = np.asarray(base_image.dataobj, dtype=np.float64)[..., 0]
with open(os.path.join(base_dir, "run.json")) as f:
    mean_brain = json.load(f)["NeuroGlowSimulation"]["MeanBrainSignal"]
sigma = mean_brain / SIM_SNR     # marginal noise sigma, in the base's intensity units
sim_mask = cli_mask(base)
print("simulated base: %s grid, %d voxels in the mask, mean brain signal %.1f, noise sigma %.2f"
      % ("x".join(map(str, base.shape)), sim_mask.sum(), mean_brain, sigma))

# Spatial smoothing: 3D Gaussian, FWHM in voxels -> sigma = FWHM / (2 sqrt(2 ln 2)).
smooth_sigma = FWHM_VOXELS / (2 * np.sqrt(2 * np.log(2)))
delta = np.zeros((15, 15, 15))
delta[7, 7, 7] = 1.0
smooth_gain = np.sqrt(np.sum(ndimage.gaussian_filter(delta, smooth_sigma) ** 2))  # std after smoothing white noise


def pink_weights(f):
    """Share of each rfft bin in the variance of the irfft series: an interior bin holds two
    unit-variance parts (real, imaginary) and appears twice (k and L - k); the Nyquist bin
    keeps only its real part, once."""
    return np.where(np.isclose(f, 0.5), 1.0, 4.0)


def pink_lag1(length):
    """Lag-1 autocorrelation of the generated 1/f process (from its spectrum)."""
    f = np.fft.rfftfreq(length)[1:]
    power = pink_weights(f) / f
    return float(np.sum(power * np.cos(2 * np.pi * f)) / np.sum(power))


TRUE_LAG1 = {"white": 0.0, "AR(1) 0.3": AR1, "AR(2) 0.4/0.2": AR2[0] / (1 - AR2[1]),
             "pink 1/f": pink_lag1(PINK_LENGTH * SIM_VOLUMES)}


def temporal_noise(model, voxels, rng):
    """Unit-variance noise, voxels x time, with the model's temporal structure."""
    n = SIM_VOLUMES
    if model == "white":
        return rng.standard_normal((voxels, n))
    if model == "AR(1) 0.3":
        out = np.empty((voxels, n))
        out[:, 0] = rng.standard_normal(voxels)            # stationary start
        for s in range(1, n):
            out[:, s] = AR1 * out[:, s - 1] + np.sqrt(1 - AR1 ** 2) * rng.standard_normal(voxels)
        return out
    if model == "AR(2) 0.4/0.2":
        phi1, phi2 = AR2
        burn = 200                                           # samples to forget the zero start
        x = np.zeros((voxels, n + burn))
        for s in range(2, n + burn):
            x[:, s] = phi1 * x[:, s - 1] + phi2 * x[:, s - 2] + rng.standard_normal(voxels)
        # Marginal variance of an AR(2) with unit innovations.
        gamma0 = (1 - phi2) / ((1 + phi2) * ((1 - phi2) ** 2 - phi1 ** 2))
        return x[:, burn:] / np.sqrt(gamma0)
    if model == "pink 1/f":
        # Spectral shaping: white Gaussian Fourier coefficients times f^(-1/2) (power 1/f),
        # no DC, over PINK_LENGTH runs, then the first run cut out.
        length = PINK_LENGTH * n
        f = np.fft.rfftfreq(length)
        amplitude = np.zeros_like(f)
        amplitude[1:] = f[1:] ** -0.5
        out = np.empty((voxels, n))
        for begin in range(0, voxels, 8192):                 # chunks: bounded memory
            count = min(8192, voxels - begin)
            spectrum = (rng.standard_normal((count, f.size)) + 1j * rng.standard_normal((count, f.size))) * amplitude
            out[begin:begin + count] = np.fft.irfft(spectrum, n=length, axis=1)[:, :n]
        # Normalise by the process's variance (Parseval over the generated spectrum), not by
        # each voxel's sample variance, so voxels keep their natural spread.
        variance = np.sum(pink_weights(f) * amplitude ** 2) / length ** 2
        return out / np.sqrt(variance)
    raise ValueError(model)


def simulated_run(model, seed):
    """Base + smoothed noise, written as float32 NIfTI (TR 2 s); returns the path."""
    path = os.path.join(WORK, "sim-%s-seed%d.nii" % (re.sub(r"\W+", "", model), seed))
    if os.path.exists(path):
        return path
    rng = np.random.default_rng([seed, NOISE_MODELS.index(model)])
    noise = temporal_noise(model, base.size, rng).reshape(base.shape + (SIM_VOLUMES,))
    noise = ndimage.gaussian_filter(noise, (smooth_sigma, smooth_sigma, smooth_sigma, 0)) / smooth_gain
    run = (base[..., None] + sigma * noise).astype(np.float32)
    header = base_image.header.copy()
    header.set_xyzt_units("mm", "sec")
    image = nibabel.Nifti1Image(run, base_image.affine, header)
    image.header.set_zooms(base_image.header.get_zooms()[:3] + (SIM_TR,))
    nibabel.save(image, path)
    return path


sim_cells = {}
sim_diagnostics = {}
for model in NOISE_MODELS:
    for seed in SEEDS:
        path = simulated_run(model, seed)
        if seed == SEEDS[0]:
            # Noise power at the task frequency in this model, over both windows (the last
            # 40 volumes and the whole run), from the generated run itself.
            run = np.asarray(nibabel.load(path).dataobj, dtype=np.float64)[sim_mask]
            t = np.arange(SIM_VOLUMES) * SIM_TR
            tail = int(round(80.0 / SIM_TR))
            sim_diagnostics[model] = dict(true_lag1=TRUE_LAG1[model],
                                          power_80s=band_power(run[:, -tail:], t[-tail:]),
                                          power_whole=band_power(run, t),
                                          lag1_80s=lag1(run[:, -tail:], t[-tail:]), lag1_whole=lag1(run, t))
            d = sim_diagnostics[model]
            print("%s: true lag-1 %.3f; noise at the task frequency / white: 80 s %.2f (4 regressors %.2f),"
                  " whole run %.2f (%.2f)" % (model, d["true_lag1"], d["power_80s"]["fundamental"],
                                             d["power_80s"]["cca4"], d["power_whole"]["fundamental"],
                                             d["power_whole"]["cca4"]), flush=True)
        methods = dict(METHODS)
        if seed in DIAGNOSTIC_SEEDS:
            methods.update(DIAGNOSTIC_METHODS)
        for window_label, window in WINDOWS_SIM:
            for method, flags in methods.items():
                p, value, info = analyse(path, SIM_TR, window, flags)
                row = dict(model=model, seed=seed, window=window_label, window_s=window, method=method,
                           **tally(p, value, sim_mask, method, info))
                results["simulated"].append(row)
                sim_cells.setdefault((model, window_label, method), []).append(row)
                print("  seed %d %-24s %-28s %5d voxels (%5d tested)  p<0.05: %5d = %.4f  p<0.001: %4d = %.5f"
                      "  Neff %.1f (AR1 %.3f)%s"
                      % (seed, window_label, method, row["voxels"], row["tested"], row["counts"]["0.05"],
                         row["counts"]["0.05"] / row["voxels"], row["counts"]["0.001"],
                         row["counts"]["0.001"] / row["voxels"], info["neff"], info["noise_ar1"],
                         "  var(t)/nominal %.2f" % row["t_variance_ratio"] if "t_variance_ratio" in row else ""),
                      flush=True)
        if not KEEP:
            os.remove(path)
results["diagnostics"]["simulated"] = sim_diagnostics
for (model, window_label, method), rows in sim_cells.items():
    s = summarise(rows, "simulated %s" % model, seeds=True)
    s.update(dataset="simulated", model=model, window=window_label, method=method,
             true_lag1=TRUE_LAG1[model], seeds=[r["seed"] for r in rows])
    results["summary"].append(s)

# Analytic check of the Bartlett factor on white noise (p = 1, q = 4, mean and drift removed):
# the exact null of rho^2 is Beta(q / 2, (N - 2 - q) / 2); the CLI's factor is N - 1 - (p + q + 1) / 2.
analytic = []
for n in (30, 40, 120):
    for a in NOMINAL:
        critical = stats.chi2.isf(a, 4)
        cells = {}
        for label, factor in (("CLI factor N - 4", n - 4.0), ("drift counted, N - 5", n - 5.0)):
            r2 = 1 - np.exp(-critical / factor)
            cells[label] = float(stats.beta.sf(r2, 2, (n - 6) / 2))
        analytic.append(dict(n=n, nominal=a, **cells))
results["diagnostics"]["bartlett_white_voxel_alone"] = analytic
results["diagnostics"]["cli_regressor_lag1"] = float(np.cos(2 * np.pi * SIM_TR / PERIOD_S))
results["elapsed_s"] = time.monotonic() - STARTED

with open(os.path.join(OUT, "results.json"), "w") as f:
    json.dump(results, f, indent=1)

# ---------------------------------------------------------------------------------------
# Summary printout and results.md.
def cell_text(s, a):
    c = s["at"][str(a)]
    extra = ", seeds %.4g-%.4g" % tuple(c["seed_ci95"]) if "seed_ci95" in c else ""
    return "%.4g (%d; %.4g-%.4g%s)" % (c["fpr"], c["count"], c["ci95"][0], c["ci95"][1], extra)


print("\nSummary: FPR (count; binomial 95 % CI[, t interval over seeds]) at nominal 0.05 and 0.001")
lines = ["# p-value calibration benchmark", "",
         "Produced by `Testing/Benchmarks/calibration/run_benchmark.py`%s with `%s` on %s, %d cores (%s), %s;"
         " %.0f s." % (" --quick" if QUICK else "", NEUROGLOW, results["machine"]["cpu"], results["machine"]["cores"],
                       results["machine"]["platform"], results["machine"]["date"], results["elapsed_s"]),
         "Every number below is what that run printed (`printed.log`, which ends with this file); rerun the script"
         " to reproduce.", "",
         "FPR = share of the brain voxels (our mask, p = 1 voxels included) with p below nominal. Target: within"
         " +/-20 % of nominal (0.04-0.06 at 0.05, 0.0008-0.0012 at 0.001). Cells: FPR (false positives; Clopper-Pearson"
         " 95 % interval treating voxels as independent[; t interval over the per-seed FPRs]).", ""]
lines += ["## Headline: the two methods users get", "",
          "| data | window | method | FPR at 0.05 (x nominal) | FPR at 0.001 (x nominal; false positives / voxels) |"
          " target met at 0.05 / 0.001 |", "|---|---|---|---|---|---|"]
for s in results["summary"]:
    if s["method"] not in METHODS or (s["dataset"] == "real" and s["variant"] != "as recorded"):
        continue
    a5, a3 = s["at"]["0.05"], s["at"]["0.001"]
    lines.append("| %s | %s | %s | %.4f (%.2fx) | %.5f (%.2fx; %d / %d) | %s / %s |" % (
        "real resting, fmri1 + fmri2" if s["dataset"] == "real" else "simulated " + s["model"], s["window"],
        s["method"], a5["fpr"], a5["ratio"], a3["fpr"], a3["ratio"], a3["count"], s["voxels"],
        "yes" if a5["verdict"].startswith("met") else "no", "yes" if a3["verdict"].startswith("met") else "no"))
lines.append("")
sections = [("Real resting data (nitime fmri1 + fmri2 pooled, TR 1.35 s, 40 volumes, period 40 s)",
             [s for s in results["summary"] if s["dataset"] == "real"]),
            ("Simulated null runs (120 volumes, TR 2 s, period 40 s; %d seeds, %d for the diagnostic CCA variants)"
             % (len(SEEDS), len(DIAGNOSTIC_SEEDS)), [s for s in results["summary"] if s["dataset"] == "simulated"])]
for title, rows in sections:
    lines += ["## " + title, "",
              "| data | window | method | voxels (tested) | Neff (AR1) | FPR at 0.05 | vs target | FPR at 0.001 | vs target |"
              " FPR 0.05 / 0.001 of tested voxels | N / Neff (the CLI's assumed inflation) | GLM: var(t) / nominal |"
              " GLM: FPR 0.05 / 0.001 with t at N - 3 dof |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in rows:
        data = s["label"].replace("real resting (fmri1 + fmri2), ", "") if s["dataset"] == "real" else s["model"]
        line = "| %s | %s | %s | %d (%d) | %.1f (%.3f) | %s | %s | %s | %s | %.4f / %.5f | %.2f | %s | %s |" % (
            data, s["window"], s["method"], s["voxels"], s["tested"], np.mean(s["neff"]), np.mean(s["noise_ar1"]),
            cell_text(s, 0.05), s["at"]["0.05"]["verdict"], cell_text(s, 0.001), s["at"]["0.001"]["verdict"],
            s["at"]["0.05"]["fpr_tested"], s["at"]["0.001"]["fpr_tested"], s["assumed_inflation"],
            "%.2f" % s["t_variance_ratio"] if "t_variance_ratio" in s else "",
            "%.4f / %.5f" % (s["fpr_t_window_dof"]["0.05"], s["fpr_t_window_dof"]["0.001"])
            if "fpr_t_window_dof" in s else "")
        lines.append(line)
        print("%-58s %-30s %-28s 0.05: %-42s %s" % (s["label"], s["window"], s["method"], cell_text(s, 0.05),
                                                    s["at"]["0.05"]["verdict"]))
        print("%-58s %-30s %-28s 0.001: %-41s %s" % ("", "", "", cell_text(s, 0.001), s["at"]["0.001"]["verdict"]))
    lines.append("")
lines += ["## Diagnostics", "",
          "Noise power at the task frequency relative to white noise of the same variance (share of detrended variance"
          " explained by sin/cos at 1/40 Hz, over its white-noise expectation; `cca4`: the CCA's four regressors), and"
          " the median lag-1 autocorrelation. The CLI's Neff assumes an inflation of N / Neff.", "",
          "| data | true lag-1 | lag-1 (estimator, 80 s / whole) | power at 1/40 Hz, 80 s window | same, 4 regressors |"
          " power, whole run | same, 4 regressors |", "|---|---|---|---|---|---|---|"]
for model, d in sim_diagnostics.items():
    lines.append("| simulated %s | %.3f | %.3f / %.3f | %.2f | %.2f | %.2f | %.2f |" % (
        model, d["true_lag1"], d["lag1_80s"], d["lag1_whole"], d["power_80s"]["fundamental"], d["power_80s"]["cca4"],
        d["power_whole"]["fundamental"], d["power_whole"]["cca4"]))
for name, d in real_diagnostics.items():
    lines.append("| %s raw (whole run) | - | %.3f | - | - | %.2f | %.2f |" % (
        name, d["lag1_raw"], d["power_raw"]["fundamental"], d["power_raw"]["cca4"]))
    lines.append("| %s through the binomial 3x3 low-pass | - | %.3f | - | - | %.2f | %.2f |" % (
        name, d["lag1_lowpass"], d["power_lowpass"]["fundamental"], d["power_lowpass"]["cca4"]))
lines += ["", "Bartlett's factor on white noise, one signal (the voxel alone), exact null P(p < nominal):", "",
          "| N | nominal | CLI factor N - 4 | with the drift counted, N - 5 |", "|---|---|---|---|"]
for r in analytic:
    lines.append("| %d | %g | %.5f | %.5f |" % (r["n"], r["nominal"], r["CLI factor N - 4"], r["drift counted, N - 5"]))
lines += ["", "The CLI's regressor lag-1 for Neff at TR 2 s, period 40 s: cos(2 pi TR / period) = %.3f."
          % results["diagnostics"]["cli_regressor_lag1"], "",
          "Chart: `fpr_vs_nominal.png` (FPR against nominal p, log axes, identity line and the +/-20 % band)."]
with open(os.path.join(OUT, "results.md"), "w") as f:
    f.write("\n".join(lines) + "\n")
print("\nresults.md, as written:\n")
print("\n".join(lines))

# ---------------------------------------------------------------------------------------
# Chart: FPR against nominal p per data set; one line per method and window.
panels = [("real resting, fmri1 + fmri2 (40 vol., TR 1.35 s)",
           lambda s: s["dataset"] == "real" and s["variant"] == "as recorded")]
panels += [("simulated %s (%d seeds)" % (m, len(SEEDS)), lambda s, m=m: s["dataset"] == "simulated" and s["model"] == m)
           for m in NOISE_MODELS]
fig, axes = plt.subplots(2, 3, figsize=(14, 9.2), sharex=True, sharey=True)
axes = axes.ravel()
colours = {"CCA restricted (5 filters)": "tab:red", "GLM": "tab:green", "CCA voxel alone": "tab:blue",
           "CCA unrestricted (5 filters)": "tab:orange"}
for ax, (title, keep) in zip(axes, panels):
    ax.fill_between(CURVE, (1 - BAND) * CURVE, (1 + BAND) * CURVE, color="0.82", label="+/-20 % of nominal (target)")
    ax.plot(CURVE, CURVE, color="k", lw=1, label="identity (calibrated)")
    for s in results["summary"]:
        if not keep(s) or (s["dataset"] == "real" and s["window"].startswith("80 s")):
            continue   # real data: the 80 s map is the whole-run map (the run is 54 s), drawn once
        fpr = np.array(s["curve_fpr"])
        fpr[fpr == 0] = np.nan   # log axis: zero counts are not drawn
        diagnostic = s["method"] in DIAGNOSTIC_METHODS
        window = "whole run" if s["window"].startswith("whole") else s["window"].split(" (")[0]
        style = "--" if s["window"].startswith("whole") else ":" if s["window"].startswith("40 s") else "-"
        ax.plot(CURVE, fpr, color=colours[s["method"]], ls=style,
                lw=1.0 if diagnostic else 2.0, alpha=0.7 if diagnostic else 1.0,
                label="%s, %s" % (s["method"], window))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(1e-4, 0.5)
    ax.set_ylim(1e-5, 1.0)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, which="both", lw=0.5)
    ax.legend(fontsize=6.5, loc="upper left")
for ax in axes[3:]:
    ax.set_xlabel("nominal p")
for ax in axes[::3]:
    ax.set_ylabel("FPR: share of brain voxels with p < nominal")
axes[5].axis("off")
axes[5].text(0.02, 0.98, "\n".join([
    "restricted CCA, 5 filters (default) and GLM: thick",
    "diagnostic CCA variants: thin",
    "solid: 80 s window (final map); dashed: whole run",
    "dotted (real data): 40 s window",
    "real data: the 80 s window equals the whole run (54 s)",
    "zero counts not drawn (log axis)",
    "band: FPR within +/-20 % of nominal"]), va="top", fontsize=9, transform=axes[5].transAxes)
fig.suptitle("neuroglow activity: p-value calibration on null data (fictitious 40 s period)", fontsize=12)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "fpr_vs_nominal.png"), dpi=100)

if not KEEP:
    # The generated runs go; the temporary folder itself too unless the results are in it (--quick).
    subprocess.run(["rm", "-rf", os.path.join(WORK, "base")] +
                   [os.path.join(WORK, f) for f in os.listdir(WORK) if f.endswith(".nii")])
    if not os.path.abspath(OUT).startswith(os.path.abspath(WORK) + os.sep):
        subprocess.run(["rm", "-rf", WORK])
print("elapsed %.0f s; wrote %s" % (time.monotonic() - STARTED, OUT))
