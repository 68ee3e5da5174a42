#!/usr/bin/python3
"""A session's results as DICOM in the T1's frame of reference, sent to a real Orthanc:
- a T1 written here with pydicom (Colin27 resampled onto a grid turned 12 degrees, 2 mm,
  one slice per file) is the session's T1; `neuroglow session --dicom-export --pacs` on a
  replay of a simulated motor run, with the PACS not yet running: the send at the stop fails
  with one clear line and exit code 3, and the export stays in OUT/dicom;
- every exported file (pydicom) has the T1's patient, Study Instance UID and Frame of
  Reference UID, a new Series Instance UID, ImageType DERIVED\\SECONDARY and a description
  saying "not for diagnosis alone"; the manifest's SHA-256 are the files';
- dcm2niix of the whole-run map series equals the session's NIfTI export sampled in world
  space (trilinear, through fmri_to_t1.txt) within the rescale's quantisation, and of the
  thresholded series, the map where a Benjamini-Hochberg computed here passes (nearest voxel);
- the fusion series is the T1 in grey with the passing voxels in colour; the captures hold the
  slice mosaic and two 3D views that are not black (run under Xvfb);
- Orthanc started on loopback: `dicom-send` stores every instance; through the REST API each
  manifest SOP Instance UID is there once, with a file byte-identical to the one on disk;
  a wrong called AE title is rejected in one line; a resend sends nothing twice;
- a second export sent to another Orthanc (B) has B's acknowledgements in sent.json; Orthanc A
  stopped: `dicom-send` to A fails in one line, exit 3, sent.json and every file unchanged;
  A restarted: the resend succeeds and A holds every instance of both exports exactly once.
Usage: dicom_export_test.py NEUROGLOW DATA_DIR
"""
import hashlib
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
from scipy import ndimage

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dicom_series import write_t1_series  # noqa: E402
from orthanc_loopback import Orthanc  # noqa: E402

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-dicom-export-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail), flush=True)


def run(*args):
    return subprocess.run([neuroglow, *args], capture_output=True, text=True)


def sha256(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def dcm2niix(folder, name):
    out = os.path.join(work, "dcm2niix-" + name)
    os.makedirs(out)
    subprocess.run(["dcm2niix", "-z", "n", "-b", "n", "-f", name, "-o", out, folder], check=True, capture_output=True)
    files = sorted(f for f in os.listdir(out) if f.endswith(".nii"))
    return nibabel.load(os.path.join(out, files[0]))


def sample_in_world(image, reference, fmri_to_t1, order):
    """`reference` (fMRI grid NIfTI data + affine) at the world points of `image`'s voxels."""
    ijk = np.indices(image.shape[:3]).reshape(3, -1)
    world = image.affine @ np.vstack([ijk, np.ones(ijk.shape[1])])
    fmri_ijk = (np.linalg.inv(reference[1]) @ np.linalg.inv(fmri_to_t1) @ world)[:3]
    if order == 0:
        fmri_ijk = np.round(fmri_ijk)
    return ndimage.map_coordinates(reference[0], fmri_ijk, order=order, mode="constant", cval=0.0)


def benjamini_hochberg(p, q):
    brain = np.sort(p[p < 1.0])
    passing = np.nonzero(brain <= q * np.arange(1, brain.size + 1) / brain.size)[0]
    return brain[passing[-1]] if passing.size else 0.0


# The T1: Colin27 on a 2 mm grid turned 12 degrees about z, in Colin27's own world.
colin = nibabel.load(os.path.join(data, "ch2.nii.gz"))
turn = np.array([[np.cos(0.21), -np.sin(0.21), 0], [np.sin(0.21), np.cos(0.21), 0], [0, 0, 1]])
t1_affine = np.eye(4)
t1_affine[:3, :3] = turn @ np.diag([2.0, 2.0, 2.0])
t1_affine[:3, 3] = [-75.0, -100.0, -60.0]
t1_shape = (80, 96, 76)
ijk = np.indices(t1_shape).reshape(3, -1)
colin_ijk = (np.linalg.inv(colin.affine) @ t1_affine @ np.vstack([ijk, np.ones(ijk.shape[1])]))[:3]
t1_values = ndimage.map_coordinates(np.asarray(colin.dataobj, dtype=np.float64), colin_ijk, order=1).reshape(t1_shape)
STUDY, FRAME, T1_SERIES = generate_uid(), generate_uid(), generate_uid()
t1_folder = os.path.join(work, "t1")
write_t1_series(t1_folder, t1_values, t1_affine, STUDY, FRAME, T1_SERIES)

sim = os.path.join(work, "sim")
subprocess.run([neuroglow, "simulate", "--t1", os.path.join(data, "ch2.nii.gz"), "--atlas",
                os.path.join(data, "aal.nii.gz"), "--labels", "Precentral_L,Precentral_R", "--out", sim,
                "--volumes", "60", "--cnr", "3", "--matrix", "48,56,20", "--voxel", "4", "--quiet"], check=True)

# The session, with its PACS not running yet: the export is written, the send fails clearly.
orthanc = Orthanc(os.path.join(work, "orthanc-a"))
out = os.path.join(work, "session")
session = run("session", "--headless", "--source", "replay:%s?speed=20" % os.path.join(sim, "run.nii.gz"),
              "--t1", t1_folder, "--period", "40", "--out", out, "--brain", "off", "--no-illumination",
              "--dicom-export", "--pacs", orthanc.node(), "--pacs-timeout", "5")
refusal = [l for l in session.stderr.splitlines() if "not reachable" in l]
check("the session's send to a PACS that is down fails in one line, exit code 3",
      session.returncode == 3 and len(refusal) == 1 and
      refusal[0].startswith("neuroglow: PACS %s not reachable: connection refused" % orthanc.node()),
      "(exit %d: %s)" % (session.returncode, refusal or session.stderr[-800:]))
export = os.path.join(out, "dicom")
manifest = json.load(open(os.path.join(export, "manifest.json")))
check("... and the export stays on disk, nothing recorded as sent",
      len(manifest["files"]) > 0 and not os.path.exists(os.path.join(export, "sent.json")),
      "(%d files)" % len(manifest["files"]))

# Every file: the T1's patient, study and frame of reference; new series; digests as listed.
identity_ok, digests_ok, series = True, True, {}
for entry in manifest["files"]:
    path = os.path.join(export, entry["file"])
    ds = pydicom.dcmread(path, stop_before_pixels=True)
    identity_ok &= (ds.StudyInstanceUID == STUDY and ds.FrameOfReferenceUID == FRAME and ds.PatientID == "NG-T1-7" and
                    str(ds.PatientName) == "Glow^Test" and ds.AccessionNumber == "ACC42" and
                    ds.SeriesInstanceUID not in (T1_SERIES,) and list(ds.ImageType) == ["DERIVED", "SECONDARY"] and
                    ds.SOPInstanceUID == entry["sop_instance_uid"] and "not for diagnosis alone" in
                    ds.SeriesDescription)
    digests_ok &= sha256(path) == entry["sha256"]
    series.setdefault(ds.SeriesInstanceUID, set()).add(os.path.dirname(entry["file"]))
check("every file has the T1's patient, Study and Frame of Reference UID, DERIVED\\SECONDARY", identity_ok)
check("... four new series, one per folder", len(series) == 4 and all(len(f) == 1 for f in series.values()))
check("... the manifest's SHA-256 are the files'", digests_ok)

# The maps through dcm2niix against the NIfTI export in world space.
fmri_to_t1 = np.loadtxt(os.path.join(out, "fmri_to_t1.txt"))
activity = nibabel.load(os.path.join(out, "activity_whole_run.nii.gz"))
pvalue = np.asarray(nibabel.load(os.path.join(out, "pvalue_whole_run.nii.gz")).dataobj, dtype=np.float64)
rho = np.asarray(activity.dataobj, dtype=np.float64)
slope = float(pydicom.dcmread(os.path.join(export, "01_activity", "IM0001.dcm")).RescaleSlope)
ours = dcm2niix(os.path.join(export, "01_activity"), "activity")
expected = sample_in_world(ours, (rho, activity.affine), fmri_to_t1, 1)
apart = np.abs(ours.get_fdata().reshape(-1) - expected).max()
check("dcm2niix of the whole-run series equals the NIfTI export in world space (trilinear)",
      apart <= 0.5 * slope + 1e-5 and ours.shape[:3] == t1_shape,
      "(max %.2g apart, quantum %.2g, shape %s)" % (apart, slope, ours.shape))
below = benjamini_hochberg(pvalue, 0.05)
passing = np.where((rho > 0) & (pvalue < 1.0) & (pvalue <= below), rho, 0.0)
thresholded = dcm2niix(os.path.join(export, "02_thresholded"), "thresholded")
expected = sample_in_world(thresholded, (passing, activity.affine), fmri_to_t1, 0)
got = thresholded.get_fdata().reshape(-1)
differ = int((np.abs(got - expected) > 0.5 * slope + 1e-5).sum())
check("dcm2niix of the thresholded series is the map where Benjamini-Hochberg q 0.05 passes (nearest voxel)",
      differ <= 0.0005 * got.size and (expected != 0).sum() > 50,
      "(%d of %d voxels differ, %d shown, p <= %.2g)" % (differ, got.size, (expected != 0).sum(), below))

# The fusion: grey T1, the passing voxels in colour; the captures.
fusion_files = sorted(f for f in os.listdir(os.path.join(export, "03_fusion")))
coloured_ok, grey_ok = True, True
for name in fusion_files[::5]:
    fusion = pydicom.dcmread(os.path.join(export, "03_fusion", name))
    mask = pydicom.dcmread(os.path.join(export, "02_thresholded", name)).pixel_array != 0
    rgb = fusion.pixel_array.astype(int)
    coloured_ok &= bool(np.all(rgb[mask][:, 0] == 255) and np.all(rgb[mask][:, 2] == 0))
    grey_ok &= bool(np.all(rgb[~mask][:, 0] == rgb[~mask][:, 1]) and np.all(rgb[~mask][:, 1] == rgb[~mask][:, 2]))
check("the fusion series shows the passing voxels in colour and the rest in grey", coloured_ok and grey_ok,
      "(%s RGB, %d slices)" % (fusion.PhotometricInterpretation, len(fusion_files)))
captures = sorted(os.listdir(os.path.join(export, "04_captures")))
views = [pydicom.dcmread(os.path.join(export, "04_captures", c)).pixel_array for c in captures]
check("the captures hold the mosaic and two 3D views, none black",
      captures == ["mosaic.dcm", "view_lateral.dcm", "view_superior.dcm"] and all(v.max() > 50 for v in views),
      "(%s)" % captures)

# Orthanc up: everything arrives, byte-identical, once.
orthanc.start()
sent = run("dicom-send", export, "--pacs", orthanc.node())
check("dicom-send stores the export in Orthanc", sent.returncode == 0, sent.stderr.strip())
stored = orthanc.instances()
once = all(len(stored.get(e["sop_instance_uid"], [])) == 1 for e in manifest["files"])
identical = once and all(hashlib.sha256(orthanc.raw("/instances/%s/file" % stored[e["sop_instance_uid"]][0][0]))
                         .hexdigest() == e["sha256"] for e in manifest["files"])
check("Orthanc holds every instance once (REST), byte-identical to the file on disk", once and identical and
      len(stored) == len(manifest["files"]), "(%d stored, %d in the manifest)" % (len(stored), len(manifest["files"])))
study_ok = all(t["StudyInstanceUID"] == STUDY and t["FrameOfReferenceUID"] == FRAME
               for v in stored.values() for _, t in v)
check("... in the T1's study and frame of reference", study_ok and len(orthanc.get("/studies")) == 1)
rejected = run("dicom-send", export + "-none", "--pacs", orthanc.node())  # sanity: a missing export
check("a folder that is no export is refused with exit code 2", rejected.returncode == 2, rejected.stderr.strip())
malformed = run("dicom-send", export, "--pacs", "ORTHANC@127.0.0.1")
check("a malformed --pacs is refused in one line, exit code 2", malformed.returncode == 2 and
      malformed.stderr.strip().count("\n") == 0 and "AET@HOST:PORT" in malformed.stderr, malformed.stderr.strip())
os.remove(os.path.join(export, "sent.json"))
wrong = run("dicom-send", export, "--pacs", orthanc.node("NOT_ORTHANC"))
lines = wrong.stderr.strip().splitlines()
check("a wrong called AE title is rejected in one line, exit code 3", wrong.returncode == 3 and len(lines) == 1 and
      "not reachable: association rejected" in lines[0], wrong.stderr.strip())
again = run("dicom-send", export, "--pacs", orthanc.node())
record = json.load(open(os.path.join(export, "sent.json")))
check("a resend records every instance again without a second copy in Orthanc",
      again.returncode == 0 and len(record[orthanc.node()]) == len(manifest["files"]) and
      len(orthanc.get("/instances")) == len(manifest["files"]))
twice = run("dicom-send", export, "--pacs", orthanc.node())
check("... and once everything is acknowledged, nothing is sent", twice.returncode == 0 and
      json.loads(twice.stdout)["sent"]["sent_now"] == 0)

# A second export, acknowledged by Orthanc B; Orthanc A stopped: refused, nothing changed.
other = Orthanc(os.path.join(work, "orthanc-b"))
other.start()
second = os.path.join(work, "second")
made = run("dicom-export", out, "--out", second, "--no-3d", "--pacs", other.node())
other.stop()
second_manifest = json.load(open(os.path.join(second, "manifest.json")))
check("dicom-export writes and sends a finished session", made.returncode == 0 and
      len(json.load(open(os.path.join(second, "sent.json")))[other.node()]) == len(second_manifest["files"]),
      made.stderr.strip()[-300:])
orthanc.stop()
before = {os.path.join(root, n): sha256(os.path.join(root, n)) for root, _, names in os.walk(second) for n in names}
down = run("dicom-send", second, "--pacs", orthanc.node(), "--pacs-timeout", "3")
lines = down.stderr.strip().splitlines()
after = {os.path.join(root, n): sha256(os.path.join(root, n)) for root, _, names in os.walk(second) for n in names}
check("Orthanc stopped: dicom-send fails in one clear line, exit code 3",
      down.returncode == 3 and len(lines) == 1 and
      lines[0].startswith("neuroglow: PACS %s not reachable: connection refused" % orthanc.node()), down.stderr.strip())
check("... sent.json and every file of the export unchanged", before == after and len(after) > 100 and
      os.path.join(second, "sent.json") in after, "(%d files)" % len(after))
orthanc.start()
back = run("dicom-send", second, "--pacs", orthanc.node())
stored = orthanc.instances()
every = [e["sop_instance_uid"] for e in manifest["files"] + second_manifest["files"]]
check("Orthanc back: the resend succeeds and holds every instance of both exports exactly once",
      back.returncode == 0 and all(len(stored.get(uid, [])) == 1 for uid in every) and len(stored) == len(every),
      "(%d stored, %d expected)" % (len(stored), len(every)))
orthanc.stop()

shutil.rmtree(work)
print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
