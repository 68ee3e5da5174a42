#!/usr/bin/python3
"""The T1 from DICOM (`--t1 DIR`, `neuroglow t1 DIR --out T1.nii.gz`) against dcm2niix:
- an oblique T1 series written here with pydicom (a crop of Colin27's voxels on a grid turned
  30 degrees about x and 25 about y, anisotropic voxels, rows != columns, one slice per file
  under shuffled names, slices stacked against the normal, int16 with RescaleSlope and
  RescaleIntercept, a text file among them): the world corners of the grid (RAS mm) equal
  dcm2niix's within 0.01 mm, and every voxel equals dcm2niix's voxel at the same world point;
- the Philips enhanced multi-frame T1 of the data cache (its pixels, all zero, replaced by a
  pattern without symmetry; per-frame RescaleSlope 2.108), as a file and as a folder: the same
  (voxels within float32 rounding of the slope);
- refused with one line and exit code 2, by `t1` and by `simulate --t1`: a series with its
  middle slice removed (where the gap is), two series in one folder (each named, with its
  file count), an empty folder, a slice on another grid (the file named).
Usage: t1_dicom_test.py NEUROGLOW DATA_DIR
"""
import gzip
import os
import shutil
import subprocess
import sys
import tempfile

import nibabel
import numpy as np
import pydicom
from pydicom.uid import generate_uid

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Scripts"))
import t1_dicom_fixtures  # noqa: E402
from t1_dicom_fixtures import INTERCEPT, SLOPE, rotation  # noqa: E402

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-t1-dicom-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def write_oblique_series(folder, values, spacing, turn, origin_ras, uid, description="T1 MPRAGE oblique"):
    return t1_dicom_fixtures.write_oblique_series(folder, values, spacing, turn, origin_ras, uid, description,
                                                  study=STUDY, frame=FRAME)


def run(*args):
    return subprocess.run([neuroglow, *args], capture_output=True, text=True)


def read_t1(path, name):
    out = os.path.join(work, name + ".nii.gz")
    r = run("t1", path, "--out", out)
    if r.returncode != 0:
        check("neuroglow t1 reads %s" % name, False, r.stderr.strip())
        return None
    return nibabel.load(out)


def dcm2niix(path, name):
    """dcm2niix's NIfTI of the DICOM at `path` (a folder, or a file: its folder alone)."""
    return t1_dicom_fixtures.dcm2niix(path, os.path.join(work, "dcm2niix-" + name))


def corners(image):
    """The world (RAS mm) positions of the grid's 8 outer voxel corners, sorted."""
    return t1_dicom_fixtures.corners(image.affine, image.shape)


def compare_with_dcm2niix(what, ours, theirs, rtol=0.0):
    if ours is None:
        return
    corner_mm = np.abs(corners(ours) - corners(theirs)).max()
    check("%s: the grid's world corners equal dcm2niix's within 0.01 mm" % what, corner_mm < 0.01,
          "(%.2g mm apart)" % corner_mm)
    a, b = np.asarray(ours.dataobj, dtype=np.float64), np.asarray(theirs.get_fdata(dtype=np.float64))
    a, b = a.reshape(a.shape[:3]), b.reshape(b.shape[:3])
    # Our voxel (i, j, k) in dcm2niix's grid, through both affines: an integer index.
    ijk = np.indices(a.shape).reshape(3, -1)
    theirs_ijk = (np.linalg.inv(theirs.affine) @ ours.affine @ np.vstack([ijk, np.ones(ijk.shape[1])]))[:3]
    rounded = np.round(theirs_ijk).astype(int)
    off = np.abs(theirs_ijk - rounded).max()
    # dcm2niix may flip or permute the axes (the enhanced T1 comes out 176 x 256 x 256).
    inside = all(((rounded[d] >= 0) & (rounded[d] < b.shape[d])).all() for d in range(3))
    one_to_one = inside and sorted(a.shape) == sorted(b.shape) and \
        np.unique(np.ravel_multi_index(rounded, b.shape)).size == a.size
    check("%s: every voxel centre lands on its own one of dcm2niix's" % what, one_to_one and off < 0.01,
          "(shapes %s %s, off by %.2g voxel)" % (a.shape, b.shape, off))
    if one_to_one:
        theirs_values = b[rounded[0], rounded[1], rounded[2]]
        differ = int((np.abs(a.reshape(-1) - theirs_values) > rtol * np.abs(theirs_values)).sum())
        check("%s: voxel for voxel equal to dcm2niix's (world to world)" % what, differ == 0,
              "(%d of %d differ)" % (differ, a.size))


def expect_refusal(what, expected, *args):
    r = run(*args)
    lines = r.stderr.strip().split("\n") if r.stderr.strip() else []
    ok = r.returncode == 2 and len(lines) == 1 and lines[0].startswith("neuroglow: ") and expected in lines[0]
    check(what, ok, "-> exit %d: %s" % (r.returncode, r.stderr.strip()))


STUDY, FRAME = generate_uid(), generate_uid()
colin = nibabel.load(os.path.join(data, "ch2.nii.gz"))
crop = np.asarray(colin.dataobj, dtype=np.float64)[50:122, 60:150, 40:88]  # 72 x 90 x 48 voxels
values = np.round(crop * 3.0) * SLOPE + INTERCEPT  # exactly representable after rescaling
spacing = np.array([0.9, 1.1, 1.3])
turn = rotation(30.0, 25.0)
series_uid = generate_uid()
oblique = os.path.join(work, "oblique")
write_oblique_series(oblique, values, spacing, turn, np.array([-40.0, -55.0, 10.0]), series_uid)
with open(os.path.join(oblique, "README.txt"), "w") as text:
    text.write("exported by the scanner, not DICOM\n")

ours = read_t1(oblique, "oblique")
compare_with_dcm2niix("oblique classic series", ours, dcm2niix(oblique, "oblique"))
if ours is not None:
    expected = np.eye(4)
    expected[:3, :3], expected[:3, 3] = turn @ np.diag(spacing), [-40.0, -55.0, 10.0]
    apart = np.abs(ours.affine - expected).max()
    check("oblique classic series: the grid written is the grid made here", apart < 1e-3, "(%.2g apart)" % apart)
    same = np.array_equal(np.asarray(ours.dataobj, dtype=np.float64), values)
    check("oblique classic series: voxels as made here, rescaled", same)
one_file = os.path.join(oblique, sorted(f for f in os.listdir(oblique) if f.startswith("IM"))[5])
ours_from_file = read_t1(one_file, "oblique-from-file")
if ours is not None and ours_from_file is not None:
    check("one file of a classic series reads its whole series",
          np.array_equal(ours_from_file.affine, ours.affine) and
          np.array_equal(np.asarray(ours_from_file.dataobj), np.asarray(ours.dataobj)))

# The Philips enhanced multi-frame T1, as a file and as a folder holding it.
enhanced_folder = os.path.join(work, "enhanced")
os.makedirs(enhanced_folder)
enhanced = os.path.join(enhanced_folder, "philips_mprage.dcm")
with gzip.open(os.path.join(data, "philips_mprage.dcm.gz"), "rb") as src:
    philips = pydicom.dcmread(src)
frame, row, column = np.indices((int(philips.NumberOfFrames), philips.Rows, philips.Columns))
philips.PixelData = ((column + 3 * row + 7 * frame) % 4096).astype("<u2").tobytes()
philips.save_as(enhanced)
theirs_enhanced = dcm2niix(enhanced, "enhanced")
compare_with_dcm2niix("enhanced multi-frame file", read_t1(enhanced, "enhanced-file"), theirs_enhanced, 1e-6)
compare_with_dcm2niix("enhanced multi-frame folder", read_t1(enhanced_folder, "enhanced-folder"), theirs_enhanced,
                      1e-6)

# Refusals: one line each, exit code 2, through `t1` and a command's --t1.
gap = os.path.join(work, "gap")
shutil.copytree(oblique, gap)
middle = [f for f in os.listdir(gap) if f.startswith("IM") and
          int(pydicom.dcmread(os.path.join(gap, f), stop_before_pixels=True).InstanceNumber) == 24]
os.remove(os.path.join(gap, middle[0]))
sim = ["simulate", "--atlas", os.path.join(data, "aal.nii.gz"), "--labels", "1", "--out", os.path.join(work, "sim")]
expect_refusal("a removed middle slice is refused, saying where", "2.60 mm between slices 24 and 25 of 47", "t1",
               gap, "--out", os.path.join(work, "x.nii.gz"))
expect_refusal("... as a missing slice, by --t1 too", "(a missing slice)", *sim, "--t1", gap)
mixed = os.path.join(work, "mixed")
shutil.copytree(oblique, mixed)
localizer_uid = generate_uid()
write_oblique_series(os.path.join(work, "localizer"), values[:, :, :3], spacing, np.eye(3), np.zeros(3), localizer_uid,
                     "localizer")
for f in os.listdir(os.path.join(work, "localizer")):
    shutil.copy(os.path.join(work, "localizer", f), os.path.join(mixed, "LOC" + f))
expect_refusal("two series in one folder are refused, each named with its count",
               "2 DICOM series in this folder: ", "t1", mixed, "--out", os.path.join(work, "x.nii.gz"))
r = run("t1", mixed, "--out", os.path.join(work, "x.nii.gz"))
check("... naming both series' UIDs, descriptions and file counts",
      '%s "T1 MPRAGE oblique" (48 files)' % series_uid in r.stderr and '%s "localizer" (3 files)' % localizer_uid in
      r.stderr, r.stderr.strip())
empty = os.path.join(work, "empty")
os.makedirs(empty)
expect_refusal("an empty folder is refused", "no DICOM files in this folder", "t1", empty, "--out",
               os.path.join(work, "x.nii.gz"))
expect_refusal("... by --t1 too", "no DICOM files in this folder", *sim, "--t1", empty)
other_grid = os.path.join(work, "other-grid")
shutil.copytree(oblique, other_grid)
odd = sorted(f for f in os.listdir(other_grid) if f.startswith("IM"))[3]
ds = pydicom.dcmread(os.path.join(other_grid, odd))
ds.PixelSpacing = ["1.2000", "0.9000"]
ds.save_as(os.path.join(other_grid, odd))
expect_refusal("a slice on another grid is refused, the file named", "slices of different grids in one series: %s" % odd,
               "t1", other_grid, "--out", os.path.join(work, "x.nii.gz"))

shutil.rmtree(work)
print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
