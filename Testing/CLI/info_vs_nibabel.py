#!/usr/bin/python3
"""`neuroglow info` against nibabel, an independent NIfTI implementation: for every real
NIfTI file of the test data, dims, spacing, volume count, TR and the RAS world bounds of
the voxel centres (from nibabel's affine) must agree, and the value range must match.
Usage: info_vs_nibabel.py NEUROGLOW DATA_DIR
"""
import itertools
import json
import subprocess
import sys

import nibabel
import numpy as np

neuroglow, data = sys.argv[1], sys.argv[2]
files = ["ch2.nii.gz", "ch2bet.nii.gz", "aal.nii.gz", "anatomical.nii", "functional.nii",
         "example4d.nii.gz", "fmri1.nii.gz", "fmri2.nii.gz"]
failures = 0


def check(name, what, ours, theirs, tol):
    global failures
    ours, theirs = np.asarray(ours, float), np.asarray(theirs, float)
    if ours.shape != theirs.shape or not np.allclose(ours, theirs, atol=tol, rtol=0):
        print("FAIL: %s %s: neuroglow %s, nibabel %s" % (name, what, ours.tolist(), theirs.tolist()))
        failures += 1


for name in files:
    path = "%s/%s" % (data, name)
    info = json.loads(subprocess.run([neuroglow, "info", path], check=True,
                                     capture_output=True, text=True).stdout)
    image = nibabel.load(path)
    shape = image.shape
    zooms = image.header.get_zooms()
    corners = np.array([[i, j, k, 1.0] for i, j, k in itertools.product(
        [0, shape[0] - 1], [0, shape[1] - 1], [0, shape[2] - 1])])
    world = (image.affine @ corners.T).T[:, :3]
    bounds = np.ravel(list(zip(world.min(0), world.max(0))))
    check(name, "dims", info["dims"], shape[:3], 0)
    check(name, "spacing", info["spacing"], zooms[:3], 1e-5)
    check(name, "world_bounds", info["world_bounds"], bounds, 0.01)
    volumes = shape[3] if len(shape) > 3 else 1
    check(name, "volumes", info["volumes"], volumes, 0)
    if volumes > 1:
        tr = float(zooms[3])
        if image.header.get_xyzt_units()[1] == "msec" or tr >= 100:  # the ms quirk
            tr /= 1000.0
        check(name, "tr_s", info["tr_s"], tr, 1e-5)
    values = np.asanyarray(image.dataobj, dtype=np.float64)
    check(name, "min/max", [info["min"], info["max"]], [values.min(), values.max()], 1e-3)
    stored = image.get_data_dtype().newbyteorder("=").name  # anatomical.nii is big-endian
    if info["datatype"] != stored:
        print("FAIL: %s datatype: neuroglow %s, nibabel %s" % (name, info["datatype"], stored))
        failures += 1
    print("checked %s: %s, bounds %s" % (name, "x".join(map(str, info["dims"])),
                                         ", ".join("%.2f" % b for b in info["world_bounds"])))

print("%d passed, %d failed" % (len(files) - min(failures, len(files)), failures))
sys.exit(1 if failures else 0)
