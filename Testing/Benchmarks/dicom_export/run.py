#!/usr/bin/python3
"""DICOM export and C-STORE of a session's results on Colin27's 181 x 217 x 181 grid:
- the T1: ch2.nii.gz written as a classic DICOM series with pydicom (181 files);
- a headless session on a simulated motor run (60 volumes) with that T1;
- `neuroglow dicom-export` (maps, fusion, mosaic; --no-3d, then the 3D captures separately
  under Xvfb), median of 3 runs;
- `neuroglow dicom-send` of that export to a local Orthanc (Debian's), started on loopback
  for each run, with TCP_NODELAY=1 in Orthanc's environment and with Debian's default (Nagle
  on), median of 3;
- the same-run peer: dcm2niix converting the 181-file whole-run map series to NIfTI.
Writes results.json beside this script and prints a table.
Usage: run.py NEUROGLOW DATA_DIR [REPEATS]
"""
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import nibabel
import numpy as np
from pydicom.uid import generate_uid

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "CLI"))
from dicom_series import write_t1_series  # noqa: E402
from orthanc_loopback import Orthanc  # noqa: E402

neuroglow, data = sys.argv[1], sys.argv[2]
repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3
xvfb = os.path.join(here, "..", "..", "Scripts", "with-xvfb.sh")
work = tempfile.mkdtemp(prefix="neuroglow-dicom-bench-")


def timed(command, **kwargs):
    start = time.perf_counter()
    r = subprocess.run(command, capture_output=True, text=True, **kwargs)
    seconds = time.perf_counter() - start
    if r.returncode != 0:
        raise SystemExit("failed: %s\n%s" % (" ".join(command), r.stderr[-2000:]))
    return seconds, r


def folder_mb(folder):
    return sum(os.path.getsize(os.path.join(r, f)) for r, _, fs in os.walk(folder) for f in fs) / 1e6


colin = nibabel.load(os.path.join(data, "ch2.nii.gz"))
t1 = os.path.join(work, "t1")
write_t1_series(t1, np.asarray(colin.dataobj, dtype=np.float64), colin.affine, generate_uid(), generate_uid(),
                generate_uid())
sim = os.path.join(work, "sim")
subprocess.run([neuroglow, "simulate", "--t1", os.path.join(data, "ch2.nii.gz"), "--atlas",
                os.path.join(data, "aal.nii.gz"), "--labels", "Precentral_L,Precentral_R", "--out", sim,
                "--volumes", "60", "--cnr", "3", "--quiet"], check=True)
session = os.path.join(work, "session")
timed([neuroglow, "session", "--headless", "--source", "replay:%s?speed=20" % os.path.join(sim, "run.nii.gz"),
       "--t1", t1, "--period", "40", "--out", session, "--no-illumination"])

export_s, exports = [], []
for n in range(repeats):
    out = os.path.join(work, "export%d" % n)
    seconds, r = timed([neuroglow, "dicom-export", session, "--out", out, "--no-3d"])
    export_s.append(seconds)
    exports.append(out)
summary = json.loads(r.stdout)
files, mb = summary["files"], folder_mb(exports[0])
captures_s, _ = timed([xvfb, neuroglow, "dicom-export", session, "--out", os.path.join(work, "export3d")])

send = {}
for nodelay in (True, False):
    seconds = []
    for n in range(repeats):
        orthanc = Orthanc(os.path.join(work, "orthanc-%s-%d" % (nodelay, n)), nodelay=nodelay)
        orthanc.start()
        try:
            s, r = timed([neuroglow, "dicom-send", exports[n], "--pacs", orthanc.node()])
            assert len(orthanc.get("/instances")) == files
        finally:
            orthanc.stop()
        seconds.append(s)
        os.remove(os.path.join(exports[n], "sent.json"))
    send["nodelay" if nodelay else "nagle"] = seconds

dcm2niix_s = []
for n in range(repeats):
    out = os.path.join(work, "dcm2niix%d" % n)
    os.makedirs(out)
    s, _ = timed(["dcm2niix", "-z", "n", "-b", "n", "-f", "activity", "-o", out,
                  os.path.join(exports[0], "01_activity")])
    dcm2niix_s.append(s)

cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
results = {
    "machine": {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform()},
    "grid": list(colin.shape[:3]), "files": files, "megabytes": round(mb, 1), "repeats": repeats,
    "dicom_export_s": statistics.median(export_s), "dicom_export_runs_s": export_s,
    "dicom_export_with_3d_captures_s": captures_s,
    "cstore_s_orthanc_tcp_nodelay": statistics.median(send["nodelay"]), "cstore_runs_s_nodelay": send["nodelay"],
    "cstore_s_orthanc_debian_default": statistics.median(send["nagle"]), "cstore_runs_s_nagle": send["nagle"],
    "dcm2niix_181_files_s": statistics.median(dcm2niix_s), "dcm2niix_runs_s": dcm2niix_s,
}
with open(os.path.join(here, "results.json"), "w") as f:
    json.dump(results, f, indent=2)
print("grid %s, %d files, %.1f MB; %s, %d cores" % (results["grid"], files, mb, cpu, os.cpu_count()))
print("%-58s %8.2f s" % ("dicom-export (2 maps + fusion + mosaic, no 3D), median", results["dicom_export_s"]))
print("%-58s %8.2f s" % ("dicom-export with the two 3D captures (Xvfb, Mesa)", captures_s))
print("%-58s %8.2f s" % ("dicom-send to Orthanc, TCP_NODELAY=1, median", results["cstore_s_orthanc_tcp_nodelay"]))
print("%-58s %8.2f s" % ("dicom-send to Orthanc, Debian default (Nagle), median",
                         results["cstore_s_orthanc_debian_default"]))
print("%-58s %8.2f s" % ("peer: dcm2niix of the 181-file map series, median", results["dcm2niix_181_files_s"]))
shutil.rmtree(work)
