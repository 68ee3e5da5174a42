#!/usr/bin/python3
"""`neuroglow session --headless` on a scanner's export folder, DICOM end to end, written with
pydicom: an EPI series (Siemens mosaics from the heudiconv file, Patient ID "crlab"), the
scanner's motion-corrected copy of it (ImageType DERIVED ... MOCO, "MoCoSeries") and a localiser
("AAHScout") in one folder, and the subject's T1 as a DICOM series (Colin27 written one slice
per file):
- without --series: the EPI series is recorded, the MOCO copy and the localiser are left out
  with one log line each, saying why;
- with --series 6 (the MOCO copy's number): that series is recorded, the others left out;
- a T1 of another Patient ID: one loud line in session.log ("patient ID of the fMRI (crlab)
  differs from the T1's (NG0001): check you have the right patient"); the same patient's T1:
  none.
Usage: dicom_session_cli_test.py NEUROGLOW DATA_DIR
"""
import json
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
import mosaic_fixtures  # noqa: E402
import t1_dicom_fixtures  # noqa: E402

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-dicom-session-")
results = []
MISMATCH = "patient ID of the fMRI (crlab) differs from the T1's (NG0001): check you have the right patient"


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def write_series(folder, prefix, count, number, description, image_type):
    uid = generate_uid()
    for a in range(1, count + 1):
        path = os.path.join(folder, "%s%03d.dcm" % (prefix, a))
        mosaic_fixtures.make_mosaic(template, (base + 5 * a).astype(np.uint16), a, path, uid)
        ds = pydicom.dcmread(path)
        ds.SeriesNumber, ds.SeriesDescription, ds.ImageType = number, description, image_type
        ds.save_as(path)
    return uid


def write_t1(folder, patient_id):
    """Colin27 (181 x 217 x 181, 1 mm) as a DICOM series at its own world position."""
    colin = nibabel.load(os.path.join(data, "ch2.nii.gz"))
    values = np.round(np.asarray(colin.dataobj, dtype=np.float64)) * t1_dicom_fixtures.SLOPE + \
        t1_dicom_fixtures.INTERCEPT
    axes = colin.affine[:3, :3] / np.linalg.norm(colin.affine[:3, :3], axis=0)
    t1_dicom_fixtures.write_oblique_series(folder, values, np.linalg.norm(colin.affine[:3, :3], axis=0), axes,
                                           colin.affine[:3, 3], generate_uid(), "t1_mprage", patient_id=patient_id)


def session(t1, out, *more):
    r = subprocess.run([neuroglow, "session", "--headless", "--source", "folder:%s?gap_wait=0.3&settle=0.3" % export,
                        "--t1", t1, "--period", "20", "--out", out, "--count", "4", "--timeout", "20",
                        "--brain", "off", "--no-illumination", *more], capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stderr)
    log = open(os.path.join(out, "session.log")).read() if os.path.exists(os.path.join(out, "session.log")) else ""
    lines = [json.loads(line) for line in open(os.path.join(out, "recording", "session.jsonl"))] \
        if os.path.exists(os.path.join(out, "recording", "session.jsonl")) else []
    return r.returncode, log, [line for line in lines if line.get("event") == "volume"]


template = mosaic_fixtures.load_template(os.path.join(data, "axasc35.dcm"))
base = mosaic_fixtures.unmosaic(template)
export = os.path.join(work, "export")
os.makedirs(export)
epi = write_series(export, "epi", 4, 5, "ep2d_bold", ["ORIGINAL", "PRIMARY", "M", "ND", "MOSAIC"])
moco = write_series(export, "moco", 4, 6, "MoCoSeries", ["DERIVED", "PRIMARY", "M", "ND", "MOSAIC", "MOCO"])
scout = write_series(export, "scout", 2, 1, "AAHScout", ["ORIGINAL", "PRIMARY", "M", "ND"])
other_t1, same_t1 = os.path.join(work, "t1-other"), os.path.join(work, "t1-same")
write_t1(other_t1, "NG0001")
write_t1(same_t1, "crlab")

code, log, volumes = session(other_t1, os.path.join(work, "run-epi"))
check("the session on the EPI series ends cleanly", code == 0, "(exit %d)" % code)
check("the EPI series is recorded, 4 volumes in order",
      [v.get("index") for v in volumes] == [1, 2, 3, 4] and all(v.get("series") == epi for v in volumes),
      str([(v.get("index"), v.get("series")) for v in volumes]))
check("the MOCO copy is left out with one line saying why",
      log.count('series 6 "MoCoSeries" ignored: the scanner\'s motion-corrected copy') == 1)
check("the localiser is left out with one line saying why", log.count('series 1 "AAHScout" ignored: a localiser') == 1)
check("the fMRI of another patient than the T1's is said once, loudly",
      log.count("error: " + MISMATCH) == 1, "(%d)" % log.count(MISMATCH))

code, log, volumes = session(other_t1, os.path.join(work, "run-moco"), "--series", "6")
check("with --series 6 the MOCO copy is recorded and nothing else",
      code == 0 and len(volumes) == 4 and all(v.get("series") == moco for v in volumes),
      str([(v.get("index"), v.get("series")) for v in volumes]))
check("with --series 6 the EPI series and the localiser are left out, one line each",
      log.count('series 5 "ep2d_bold" ignored: not the chosen series (6)') == 1 and
      log.count('series 1 "AAHScout" ignored: not the chosen series (6)') == 1)
settings = json.load(open(os.path.join(work, "run-moco", "session_command.json")))
check("the chosen series is kept in session_command.json (a resume takes it again)", settings.get("series") == "6")

code, log, volumes = session(same_t1, os.path.join(work, "run-same"))
check("the same patient's T1: no warning", code == 0 and len(volumes) == 4 and MISMATCH not in log and
      "differs from the T1" not in log)

shutil.rmtree(work, ignore_errors=True)
print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
