"""CLI test: `neuroglow study make` on the Colin27 T1 (ch2.nii.gz, its scalp included) makes a
study whose stimuli are what the manifest says: "different" pairs differ by their set's
displacement (A: 4, 4, 1; B: 10, 10, 1.5 fMRI voxels), "same" pairs by the noise alone, both
recomputed from the patterns' NIfTI maps (nibabel) and from the mosaics' red pixels; the
mosaics hold 30 slices in 6 columns by 5 rows; the DVR images are the side and top views side
by side. Then answers written here are scored (table1.tsv), and the bad inputs give one line.
Usage: study_make_cli_test.py NEUROGLOW DATA_DIR   (needs an X display: run under with-xvfb.sh)
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

import nibabel
import numpy
from PIL import Image

neuroglow, data = sys.argv[1:3]
work = tempfile.mkdtemp(prefix="neuroglow-study-make-")
study = os.path.join(work, "study")
results = []
VOXEL_MM = 3.75
NOISE_VOXELS = 1.0  # bound on the centroid noise per axis: 2 x 0.25 jitter + the shape's ripple


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def run(*args):
    return subprocess.run([neuroglow, *args], capture_output=True, text=True)


def centroid(path):
    return numpy.argwhere(nibabel.load(path).get_fdata() > 0).mean(axis=0)


def mosaic_red(path):
    """The red pixels' mean position within their tiles (pixels: x to the patient's left, y posterior: radiological)."""
    image = numpy.asarray(Image.open(path).convert("RGB")).astype(int)
    red = (image[..., 0] == 255) & (image[..., 1] == 0) & (image[..., 2] == 0)
    tile_w, tile_h = (image.shape[1] - 5 * 2) // 6, (image.shape[0] - 4 * 2) // 5
    ys, xs = numpy.nonzero(red)
    return image.shape, red.sum(), numpy.array([(xs % (tile_w + 2)).mean(), (ys % (tile_h + 2)).mean()])


made = run("study", "make", "--t1", os.path.join(data, "ch2.nii.gz"), "--out", study, "--pairs", "4", "--seed", "3",
           "--view-size", "96", "--brain-template", data)
check("make succeeds", made.returncode == 0, made.stderr.strip()[-300:])
manifest = json.load(open(os.path.join(study, "study.json"))) if made.returncode == 0 else {"pairs": []}
pairs = manifest["pairs"]
check("4 pairs, 2 per set, 2 same and 2 different, conditions slices and dvr",
      len(pairs) == 4 and sorted(p["set"] for p in pairs) == ["A", "A", "B", "B"] and
      sorted(p["truth"] for p in pairs) == ["different", "different", "same", "same"] and
      [c["name"] for c in manifest.get("conditions", [])] == ["slices", "dvr"])
with open(os.path.join(study, "stimuli.tsv")) if pairs else open(os.devnull) as f:
    rows = list(csv.DictReader(f, delimiter="\t"))
check("stimuli.tsv has the manifest's truth", [(r["id"], r["truth"], float(r["shift_x"])) for r in rows] ==
      [(p["id"], p["truth"], p["shift_voxels"][0]) for p in pairs])

expected = {"A": (4.0, 4.0, 1.0), "B": (10.0, 10.0, 1.5)}
for p in pairs:
    first, second = (centroid(os.path.join(study, "patterns", "%s_%d.nii.gz" % (p["id"], n))) for n in (1, 2))
    check("%s: the manifest's centres are the maps' centroids" % p["id"],
          numpy.allclose([first, second], p["centre_voxels"], atol=1e-4))
    shift = numpy.array(p["shift_voxels"])
    size = expected[p["set"]] if p["truth"] == "different" else (0.0, 0.0, 0.0)
    check("%s (%s, %s): the shift is the set's, each axis signed" % (p["id"], p["set"], p["truth"]),
          numpy.allclose(numpy.abs(shift), size), "(%s)" % shift)
    noise = second - first - shift
    check("%s: the maps differ by that shift and noise within %.1f voxel" % (p["id"], NOISE_VOXELS),
          numpy.abs(noise).max() <= NOISE_VOXELS, "(noise %s)" % numpy.round(noise, 2))
    shapes, counts, reds = zip(*(mosaic_red(os.path.join(study, p["images"]["slices"][n])) for n in (0, 1)))
    h, w = shapes[0][:2]
    check("%s: the mosaic is 6 x 5 tiles with 2-pixel gaps" % p["id"],
          (w - 10) % 6 == 0 and (h - 8) % 5 == 0 and shapes[0] == shapes[1], "(%d x %d)" % (w, h))
    # Radiological, anterior up, 1 mm pixels (ch2): +x (RAS: to the patient's right) moves the
    # red left in the tile, +y (anterior) up.
    seen = reds[1] - reds[0]
    meant = -(second - first)[:2] * VOXEL_MM
    check("%s: the mosaics' red moves as the maps do" % p["id"],
          min(counts) > 20 and numpy.abs(seen - meant).max() < 4.0, "(%s px, maps %s mm)" % (seen, meant))
    dvr = [numpy.asarray(Image.open(os.path.join(study, p["images"]["dvr"][n])).convert("RGB")) for n in (0, 1)]
    check("%s: the DVR image is the side and top views side by side, the two patterns differ" % p["id"],
          dvr[0].shape == (96, 192, 3) and numpy.abs(dvr[0].astype(int) - dvr[1]).max() > 40)

# A participant's answers, written by hand: the first two right, then a don't know, then wrong.
truth = {p["id"]: p for p in pairs}
beh = os.path.join(study, "sub-01", "beh")
os.makedirs(beh)
wrong = {"same": "different", "different": "same"}
with open(os.path.join(beh, "sub-01_task-compare_beh.tsv"), "w") as f:
    f.write("trial\tpart\tcondition\tpair\tset\ttruth\tresponse\tresponse_time_s\tonset_s\n")
    for n, p in enumerate(sorted(pairs, key=lambda p: p["id"])):
        response = [p["truth"], p["truth"], "dontknow", wrong[p["truth"]]][n]
        f.write("%d\t0\tslices\t%s\t%s\t%s\t%s\t1.5\t%d\n" % (n + 1, p["id"], p["set"], p["truth"], response, 10 * n))
scored = run("study", "score", study)
check("score succeeds", scored.returncode == 0, scored.stderr.strip())
table = list(csv.DictReader(open(os.path.join(study, "results", "table1.tsv")), delimiter="\t")) \
    if scored.returncode == 0 else []
by_set = {}
for n, p in enumerate(sorted(pairs, key=lambda p: p["id"])):
    by_set.setdefault(p["set"], [0, 0, 0])[[0, 0, 2, 1][n]] += 1
check("table1.tsv counts the answers per set", [(r["condition"], r["set"], int(r["accurate"]), int(r["error"]),
                                                  int(r["dontknow"])) for r in table] ==
      [("slices", s, *by_set[s]) for s in "AB"] + [("dvr", s, 0, 0, 0) for s in "AB"], str(table))
check("the report and the charts are written", all(os.path.getsize(os.path.join(study, "results", f)) > 100 for f in
                                                  ("report.md", "accuracy.png", "dprime.png", "response_times.png")))

bad = [("an unknown condition", ["study", "make", "--t1", os.path.join(data, "ch2.nii.gz"), "--out",
                                 os.path.join(work, "x"), "--conditions", "slices,glow"], "unknown condition 'glow'"),
       ("an odd number of pairs", ["study", "make", "--t1", os.path.join(data, "ch2.nii.gz"), "--out",
                                   os.path.join(work, "x"), "--pairs", "5"], "--pairs must be an even number"),
       ("a study made twice", ["study", "make", "--t1", os.path.join(data, "ch2.nii.gz"), "--out", study],
        "study.json exists"),
       ("scoring a folder without a study", ["study", "score", work], "no study manifest")]
for what, args, says in bad:
    r = run(*args)
    check("%s: one line, exit 2" % what, r.returncode == 2 and says in r.stderr and r.stderr.count("\n") == 1,
          "(%d: %s)" % (r.returncode, r.stderr.strip()))

# Without neuroglow-study beside it, `study run` says so in one line (a copy alone in a folder).
alone = os.path.join(work, "alone")
os.makedirs(alone)
shutil.copy(neuroglow, alone)
r = subprocess.run([os.path.join(alone, "neuroglow"), "study", "run", study, "--participant", "01", "--order",
                    "slices-first"], capture_output=True, text=True)
check("study run without neuroglow-study: one line, exit 2",
      r.returncode == 2 and "neuroglow-study" in r.stderr and r.stderr.count("\n") == 1, r.stderr.strip())

shutil.rmtree(work) if not os.environ.get("KEEP") else print(work)
failed = results.count(False)
print("%d passed, %d failed" % (len(results) - failed, failed))
sys.exit(1 if failed else 0)
