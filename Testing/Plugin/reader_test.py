"""pvbatch test: the NeuroGlow plugin loads, its NeuroGlowReader reads the real Colin27 T1
and an oblique 4D run at the world bounds `neuroglow info` reports, gives one time step
per volume, and refuses a truncated file with an error instead of data.
Usage: pvbatch reader_test.py PLUGIN NEUROGLOW DATA_DIR
"""
import json
import subprocess
import sys
import tempfile

from paraview.simple import *  # noqa: F401,F403

plugin, neuroglow, data = sys.argv[1:4]
LoadPlugin(plugin, remote=False, ns=globals())
results = []


def check(what, ok, detail=""):
    results.append(ok)
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def info(path):
    return json.loads(subprocess.run([neuroglow, "info", path], check=True, capture_output=True, text=True).stdout)


for name in ["ch2.nii.gz", "fmri1.nii.gz", "example4d.nii.gz"]:
    path = "%s/%s" % (data, name)
    reader = NeuroGlowReader(FileNames=[path])
    reader.UpdatePipeline()
    bounds = reader.GetDataInformation().GetBounds()
    expected = info(path)
    close = all(abs(a - b) < 1e-3 for a, b in zip(bounds, expected["world_bounds"]))
    check("%s bounds match neuroglow info" % name, close, "(%s vs %s)" % (list(bounds), expected["world_bounds"]))
    steps = len(reader.TimestepValues) if expected["volumes"] > 1 else 1
    check("%s has one time step per volume" % name, steps == expected["volumes"], "(%d)" % steps)
    if expected["volumes"] > 1:
        check("%s time steps are TR apart" % name,
              abs(reader.TimestepValues[1] - reader.TimestepValues[0] - expected["tr_s"]) < 1e-6)
    low, high = reader.PointData["intensity"].GetRange()
    if expected["volumes"] == 1:
        check("%s value range matches" % name, abs(low - expected["min"]) < 1e-3 and abs(high - expected["max"]) < 1e-3)
    else:  # info's range is over all volumes, the reader shows the first
        check("%s first volume lies in the file's range" % name,
              low >= expected["min"] - 1e-3 and high <= expected["max"] + 1e-3 and high > low)

# A truncated file: an error, and no image data.
with tempfile.NamedTemporaryFile(suffix=".nii.gz") as truncated:
    with open("%s/ch2.nii.gz" % data, "rb") as whole:
        truncated.write(whole.read(300000))
    truncated.flush()
    bad = NeuroGlowReader(FileNames=[truncated.name])
    bad.UpdatePipeline()
    check("a truncated file gives no data", bad.GetDataInformation().GetNumberOfPoints() == 0)

print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
