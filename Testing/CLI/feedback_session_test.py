#!/usr/bin/python3
"""Neurofeedback through `neuroglow session --headless`, received by a real UDP client here:
a simulated motor run (CNR 1) with a dropped acquisition, a spike and a sudden 3 mm head jump
is replayed from a folder of 3D volumes; the target ROI is the simulated activation (a mask on
the fMRI grid). Checked with numpy only:
  - one message per acquisition index, in order, none repeated, the dropped one "missing";
  - the value tracks the true ROI time course (the simulator's expected response) with r >= 0.8;
  - the jump's volumes are held, flagged "censored" (or "spike"), the simulated spike's sent
    (held if the session flags it); feedback.jsonl holds exactly what the client received;
  - arrival -> value sent is recorded per volume (the benchmark measures it properly).
Usage: feedback_session_test.py NEUROGLOW DATA_DIR
"""
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import threading

import nibabel
import numpy as np
from scipy import ndimage

neuroglow, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-feedback-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


sim = os.path.join(work, "sim")
acquisitions, tr = 80, 2.0
subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data,
                "--labels", "Precentral_L,Precentral_R", "--out", sim, "--volumes", str(acquisitions), "--cnr", "1",
                "--motion-mm", "0.3", "--motion-deg", "0.3", "--drop", "1", "--spikes", "1", "--seed", "5",
                "--quiet"], check=True)
run = nibabel.load(os.path.join(sim, "run.nii.gz"))
frames = np.asarray(run.dataobj).astype(np.float32)
rows = [l.rstrip("\n").split("\t") for l in open(os.path.join(sim, "truth", "volumes.tsv"))][1:]
acquisition_of = [int(r[1]) for r in rows]
spiked = [int(r[1]) for r in rows if r[3] != "n/a"]
dropped = sorted(set(range(acquisitions)) - set(acquisition_of))
# A sudden jump: two volumes in the second half moved 3 mm along x (then back).
jump = [acquisition_of[-20], acquisition_of[-19]]
folder = os.path.join(work, "volumes")
os.makedirs(folder)
for v, a in enumerate(acquisition_of):
    voxels = frames[..., v]
    if a in jump:
        voxels = ndimage.shift(voxels, (3.0 / run.header.get_zooms()[0], 0, 0), order=1)
    nibabel.save(nibabel.Nifti1Image(voxels.astype(np.float32), run.affine, run.header),
                 os.path.join(folder, "vol_%04d.nii" % a))
truth = nibabel.load(os.path.join(sim, "truth", "activation.nii.gz"))
mask = os.path.join(work, "motor_mask.nii.gz")
nibabel.save(nibabel.Nifti1Image((truth.get_fdata() > 0).astype(np.uint8), truth.affine), mask)

received = []
receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
receiver.bind(("127.0.0.1", 0))
receiver.settimeout(0.5)
port = receiver.getsockname()[1]
stop = threading.Event()


def listen():
    while not stop.is_set():
        try:
            received.append(json.loads(receiver.recv(65536).decode()))
        except socket.timeout:
            pass


listener = threading.Thread(target=listen)
listener.start()
out = os.path.join(work, "session")
printed = subprocess.run([neuroglow, "session", "--headless", "--source", "replay:%s?speed=4&tr=%g" % (folder, tr),
                          "--t1", "%s/ch2.nii.gz" % data, "--period", "40", "--out", out, "--no-illumination",
                          "--brain", "off", "--roi", mask + ",motor", "--feedback", "udp://127.0.0.1:%d" % port],
                         capture_output=True, text=True, timeout=600)
stop.set()
listener.join()
if printed.returncode != 0:
    print(printed.stderr)
    raise SystemExit("session failed")

indices = [m["index"] for m in received]
first = acquisition_of[0]
check("one message per acquisition, in order, none repeated",
      indices == list(range(first, acquisition_of[-1] + 1)), "(%d messages)" % len(indices))
by_index = {m["index"]: m for m in received}
check("the dropped acquisition is sent, flagged missing",
      dropped and all("missing" in by_index[d]["flags"] for d in dropped), "(dropped %s)" % dropped)
# FD is framewise: the jump and the move back are 3 mm each (censored); the volume between
# them moved little from the one before, but its signal jumped (a spike): all three are held.
back = jump[-1] + 1
moves = [jump[0], back]
check("the head jump and the move back are flagged censored, and every value around them held",
      all("censored" in by_index[j]["flags"] for j in moves) and
      all(by_index[j]["raw"] is None and by_index[j]["value"] == by_index[j - 1]["value"] for j in jump + [back]),
      "(%s)" % [by_index[j]["flags"] for j in jump + [back]])
spike_flags = [by_index[s]["flags"] for s in spiked]
check("the spike's volume is sent (and held if the session flags the spike)",
      all(s in by_index for s in spiked) and all(("spike" not in f) or by_index[s]["raw"] is None
                                                  for s, f in zip(spiked, spike_flags)), "(%s)" % spike_flags)
recorded = [json.loads(l) for l in open(os.path.join(out, "feedback.jsonl"))]
check("feedback.jsonl holds exactly what the client received", recorded == received)

# The true ROI time course: the simulator's expected response at each acquisition (blocks of
# 20 s task first), through SPM's canonical HRF as the session models it; compared where the
# value is the volume's own (not held, baseline known).
def hrf(t):
    from math import gamma
    return np.where(t > 0, t ** 5 * np.exp(-t) / gamma(6) - t ** 15 * np.exp(-t) / gamma(16) / 6, 0.0)


fine = np.arange(0, acquisitions * tr + 32, 0.1)
boxcar = ((fine % 40.0) < 20.0).astype(float)
response = np.convolve(boxcar, hrf(np.arange(0, 32, 0.1)))[:len(fine)]
used = [m for m in received if m["raw"] is not None]
expected = np.interp([m["acquisition_s"] for m in used], fine, response)
r = float(np.corrcoef([m["value"] for m in used], expected)[0, 1])
check("the value tracks the true ROI time course", r >= 0.8, "(r = %.3f over %d volumes)" % (r, len(used)))
latency = [1e3 * (m["sent_s"] - m["arrival_s"]) for m in used]
check("arrival -> sent is recorded for every used volume", len(latency) == len(used) and min(latency) >= 0,
      "(median %.1f ms)" % np.median(latency))

shutil.rmtree(work)
print("%d of %d checks passed" % (sum(results), len(results)))
sys.exit(0 if all(results) else 1)
