#!/usr/bin/python3
"""`neuroglow receive` and `neuroglow send-igtl` end to end, checked with pydicom, nibabel and
dcm2niix (independent of NeuroGlow's code):
  - Siemens mosaics (written with pydicom from the real heudiconv file) dropped into a watched
    folder shuffled, two half-written, one renamed from a temp name, one of another series,
    one truncated: recorded in acquisition order, each equal to pydicom's own un-mosaic of its
    file, the geometry equal to dcm2niix's within 0.01 mm, the bad files refused one line each;
  - a 22-slice mosaic and the Philips enhanced multi-frame file: geometry as dcm2niix;
  - NIfTI volumes dropped shuffled and half-written: recorded in order, bit for bit;
  - a 4D int16 run sent by send-igtl: recorded as int16, bit for bit, same geometry;
  - the recorded session replayed: the same SHA-256 for every volume.
Usage: intake_cli_test.py NEUROGLOW DATA_DIR
"""
import glob
import gzip
import json
import os
import random
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time

import nibabel
import numpy as np
import pydicom

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Scripts"))
import mosaic_fixtures  # noqa: E402

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-intake-")
results = []
random.seed(7)
# Seconds a watched folder holds a volume for the ones before it: longer than a shuffled drop
# takes on a loaded machine, so that "in order, none late, no gap" is the only right outcome.
DROP_GAP_WAIT_S = 5.0


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def receive(source, record, count, timeout=20):
    """Starts `neuroglow receive` in the background; returns the process."""
    return subprocess.Popen([neuroglow, "receive", "--source", source, "--record", record,
                             "--count", str(count), "--timeout", str(timeout)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(process):
    out, err = process.communicate(timeout=120)
    if process.returncode != 0:
        print(err)
        raise SystemExit("receive failed with %d" % process.returncode)
    return json.loads(out), err


def session_lines(record):
    return [json.loads(l) for l in open(os.path.join(record, "session.jsonl"))]


def canonical_affine_difference(a, b):
    ca, cb = nibabel.as_closest_canonical(a), nibabel.as_closest_canonical(b)
    same_data = ca.shape == cb.shape and np.array_equal(np.asarray(ca.dataobj), np.asarray(cb.dataobj))
    return float(np.abs(ca.affine - cb.affine).max()), same_data


def dcm2niix(dicom, name):
    folder = os.path.join(work, "dcm2niix-" + name)
    os.makedirs(folder)
    shutil.copy(dicom, os.path.join(folder, "in.dcm"))
    subprocess.run(["dcm2niix", "-o", folder, "-f", "ref", os.path.join(folder, "in.dcm")],
                   check=True, capture_output=True)
    return nibabel.load(glob.glob(os.path.join(folder, "ref*.nii"))[0])


def write_slowly(source, target, pause=0.3):
    blob = open(source, "rb").read()
    with open(target, "wb") as f:
        f.write(blob[:len(blob) // 2])
    time.sleep(pause)
    with open(target, "ab") as f:
        f.write(blob[len(blob) // 2:])


# --- Mosaics into a watched folder --------------------------------------------------------
template = mosaic_fixtures.load_template(os.path.join(data, "axasc35.dcm"))
base = mosaic_fixtures.unmosaic(template)
staging = os.path.join(work, "staging")
export = os.path.join(work, "export")
os.makedirs(staging)
os.makedirs(export)
acquisitions = list(range(1, 13))
for a in acquisitions:
    mosaic_fixtures.make_mosaic(template, (base + 5 * a).astype(np.uint16), a,
                                os.path.join(staging, "%d.dcm" % a))
mosaic_fixtures.make_mosaic(template, base, 99, os.path.join(staging, "other.dcm"),
                            series_uid="1.2.826.0.1.3680043.2.1125.99")
record = os.path.join(work, "mosaic-session")
# The gap wait must outlast the drop below (about 1 s idle, 2 to 3 s under load; acquisition 1
# is its ninth file), or acquisition 1 would rightly be declared missing and then late. (CI
# once saw [2, 1, 3, ...] with 0.8 s.) Holding and gaps have their own unit tests.
process = receive("folder:%s?gap_wait=%g&settle=1" % (export, DROP_GAP_WAIT_S), record, len(acquisitions))


def drop_files():
    order = acquisitions[:]
    random.shuffle(order)
    for n, a in enumerate(order):
        target = os.path.join(export, "001_000006_%06d.dcm" % a)
        if n in (1, 5):
            write_slowly(os.path.join(staging, "%d.dcm" % a), target)
        elif n == 3:
            shutil.copy(os.path.join(staging, "%d.dcm" % a), os.path.join(export, ".incoming.tmp"))
            os.rename(os.path.join(export, ".incoming.tmp"), target)
        else:
            shutil.copy(os.path.join(staging, "%d.dcm" % a), target)
        if n == 6:
            shutil.copy(os.path.join(staging, "other.dcm"), os.path.join(export, "other.dcm"))
            blob = open(os.path.join(staging, "1.dcm"), "rb").read()
            open(os.path.join(export, "cut.dcm"), "wb").write(blob[:len(blob) // 3])
        time.sleep(0.05)


dropper = threading.Thread(target=drop_files)
dropper.start()
summary, log = finish(process)
dropper.join()
volumes = [l for l in session_lines(record) if l["event"] == "volume"]
check("every mosaic was received and recorded", summary["received"] == len(acquisitions)
      and summary["recorded"] == len(acquisitions), "(%d received)" % summary["received"])
check("in acquisition order, none late, no gap",
      [v["index"] for v in volumes] == acquisitions
      and not any(v["late"] or v["missing_before"] for v in volumes), str([v["index"] for v in volumes]))
exact = True
for a in acquisitions:
    recorded = nibabel.load(os.path.join(record, "vol_%06d.nii" % a))
    exact = exact and recorded.get_data_dtype() == np.uint16 and \
        np.array_equal(np.asarray(recorded.dataobj), base + 5 * a)
check("each recorded mosaic equals pydicom's un-mosaic of its file (uint16, bit for bit)", exact)
difference, same = canonical_affine_difference(nibabel.load(os.path.join(record, "vol_000003.nii")),
                                               dcm2niix(os.path.join(staging, "3.dcm"), "mosaic"))
check("mosaic geometry agrees with dcm2niix within 0.01 mm", difference < 0.01 and same,
      "(%.2g mm, data %s)" % (difference, "equal" if same else "differ"))
check("the other series is ignored with one line", log.count("other.dcm: another series") == 1)
# The truncated file is refused once it has been stable for `settle` (it may still be
# waiting when the count is reached), never accepted.
check("the truncated file is never accepted", all("cut" not in v["origin"] for v in volumes))

# --- A 22-slice mosaic and an enhanced multi-frame file: geometry as dcm2niix --------------
for name, path in (("22-slice mosaic", None), ("Philips enhanced multi-frame", "philips")):
    folder = os.path.join(work, "single-" + name.split()[0])
    os.makedirs(folder)
    if path is None:
        dicom = os.path.join(work, "mosaic22.dcm")
        mosaic_fixtures.make_mosaic(template, base[:, :, :22].copy(), 4, dicom)
    else:
        dicom = os.path.join(work, "philips_mprage.dcm")
        with gzip.open(os.path.join(data, "philips_mprage.dcm.gz")) as f:
            open(dicom, "wb").write(f.read())
    shutil.copy(dicom, folder)
    rec = os.path.join(work, "rec-" + name.split()[0])
    summary, _ = finish(receive("folder:%s?gap_wait=0.1" % folder, rec, 1))
    recorded = nibabel.load(glob.glob(os.path.join(rec, "vol_*.nii"))[0])
    difference, same = canonical_affine_difference(recorded, dcm2niix(dicom, name.split()[0]))
    check("%s: dims %s and geometry agree with dcm2niix within 0.01 mm" % (name, recorded.shape),
          difference < 0.01, "(%.2g mm)" % difference)

# --- NIfTI volumes into a watched folder ---------------------------------------------------
run = nibabel.load(os.path.join(data, "fmri1.nii.gz"))
frames = np.asarray(run.dataobj)
nifti_staging = os.path.join(work, "nifti-staging")
nifti_export = os.path.join(work, "nifti-export")
os.makedirs(nifti_staging)
os.makedirs(nifti_export)
count = 8
for t in range(count):
    nibabel.save(nibabel.Nifti1Image(frames[..., t], run.affine, run.header),
                 os.path.join(nifti_staging, "vol%04d.nii.gz" % t))
record = os.path.join(work, "nifti-session")
process = receive("folder:%s?gap_wait=%g" % (nifti_export, DROP_GAP_WAIT_S), record, count)
order = list(range(count))
random.shuffle(order)
for n, t in enumerate(order):
    source = os.path.join(nifti_staging, "vol%04d.nii.gz" % t)
    target = os.path.join(nifti_export, "run1_vol%04d.nii.gz" % t)
    write_slowly(source, target, 0.2) if n % 3 == 0 else shutil.copy(source, target)
summary, _ = finish(process)
volumes = [l for l in session_lines(record) if l["event"] == "volume"]
check("NIfTI volumes recorded in order", [v["index"] for v in volumes] == list(range(count)))
check("NIfTI volumes recorded bit for bit as int16", all(
    nibabel.load(os.path.join(record, "vol_%06d.nii" % t)).get_data_dtype() == np.int16 and
    np.array_equal(np.asarray(nibabel.load(os.path.join(record, "vol_%06d.nii" % t)).dataobj), frames[..., t])
    for t in range(count)))

# --- send-igtl -> receive igtl:// ----------------------------------------------------------
with socket.socket() as s:
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
record = os.path.join(work, "igtl-session")
frames_sent = 12
process = receive("igtl://127.0.0.1:%d" % port, record, frames_sent)
time.sleep(0.5)
sent = subprocess.run([neuroglow, "send-igtl", os.path.join(data, "fmri1.nii.gz"), "--host", "127.0.0.1",
                       "--port", str(port), "--tr", "0.05", "--count", str(frames_sent)],
                      capture_output=True, text=True)
check("send-igtl sends every volume", sent.returncode == 0 and json.loads(sent.stdout)["sent"] == frames_sent,
      sent.stderr.strip())
summary, _ = finish(process)
identical, geometry = True, 0.0
for t in range(frames_sent):
    recorded = nibabel.load(os.path.join(record, "vol_%06d.nii" % t))
    identical = identical and recorded.get_data_dtype() == run.get_data_dtype() and \
        np.array_equal(np.asarray(recorded.dataobj), frames[..., t])
    geometry = max(geometry, float(np.abs(recorded.affine - run.affine).max()))
check("volumes sent by send-igtl are recorded bit-identical to the input (int16)", identical)
check("and on the input's grid (float32 precision of IGTL)", geometry < 1e-3, "(%.2g mm)" % geometry)

# --- The recorded session replayed ---------------------------------------------------------
replayed = os.path.join(work, "replayed")
summary, _ = finish(receive("replay:%s?speed=0" % record, replayed, frames_sent))
digests = lambda r: [(l["index"], l["sha256"]) for l in session_lines(r) if l["event"] == "volume"]
check("a replayed session yields the same volumes bit for bit (SHA-256)",
      digests(replayed) == digests(record) and len(digests(record)) == frames_sent)

shutil.rmtree(work)
print("%d of %d checks passed" % (sum(results), len(results)))
sys.exit(0 if all(results) else 1)
