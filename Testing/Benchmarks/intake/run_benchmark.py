#!/usr/bin/python3
"""Intake latency: from the moment a volume is complete at the source to the moment
`neuroglow receive` hands it on (decoded, checked, ordered and already recorded to disk with
fsync), for
  - a 64x64x22 Siemens mosaic DICOM renamed into a watched folder (inotify), 200 volumes;
  - the same volumes as OpenIGTLink IMAGE messages from `neuroglow send-igtl`, 200 volumes;
and, in the same run, the conventional route a peer tool takes for each mosaic file:
`dcm2niix -s y` converting it alone to NIfTI (the peer's time is its whole run for one file).

Both programs read CLOCK_MONOTONIC (Python's time.monotonic(), C++'s steady_clock), so the
writer's "complete" and the receiver's "delivered" are on one clock. The first volume of the
folder run waits `gap_wait` by design (a lower acquisition may still come) and is reported
apart. Target: <= 20 ms median on this machine.

Writes results.json, results.md and latency.png next to this script and prints what it
measured. Usage: run_benchmark.py [--neuroglow PATH] [--data DIR] [--volumes N]
"""
import argparse
import json
import os
import platform
import shutil
import socket
import subprocess
import sys
import tempfile
import time

import nibabel
import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "Scripts"))
import mosaic_fixtures  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("--neuroglow", default=os.path.join(here, "..", "..", "..", "build", "Logic", "CLI", "neuroglow"))
parser.add_argument("--data", default=os.path.expanduser("~/.cache/neuroglow/data"))
parser.add_argument("--volumes", type=int, default=200)
parser.add_argument("--interval", type=float, default=0.1, help="seconds between volumes at the source")
args = parser.parse_args()
neuroglow = os.path.abspath(args.neuroglow)
work = tempfile.mkdtemp(prefix="neuroglow-intake-bench-")


def machine():
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    dcm2niix = subprocess.run(["dcm2niix", "--version"], capture_output=True, text=True)
    version = (dcm2niix.stdout + dcm2niix.stderr).strip().splitlines()[-1]
    return {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform(), "peers": {"dcm2niix": version}}


def stats(ms):
    ms = np.asarray(ms)
    return {"n": int(ms.size), "median_ms": float(np.median(ms)), "p99_ms": float(np.percentile(ms, 99)),
            "max_ms": float(ms.max()), "min_ms": float(ms.min())}


def receive(source, record, count):
    return subprocess.Popen([neuroglow, "receive", "--source", source, "--record", record,
                             "--count", str(count), "--timeout", "30"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(process):
    out, err = process.communicate(timeout=600)
    if process.returncode != 0:
        raise SystemExit("receive failed: " + err)
    return json.loads(out)


# 200 distinct 64x64x22 volumes: the real mosaic's first 22 slices with a little noise.
rng = np.random.default_rng(3)
template = mosaic_fixtures.load_template(os.path.join(args.data, "axasc35.dcm"))
base = mosaic_fixtures.unmosaic(template)[:, :, :22].astype(np.int32)
# The folder run starts with the volumes that arrive while the first is held for gap_wait
# (2 s, by design); the statistics are over the `--volumes` after them.
gap_wait = 2.0
startup = int(np.ceil(gap_wait / args.interval)) + 1
total = args.volumes + startup
volumes = [np.clip(base + rng.integers(0, 20, base.shape), 0, 32767).astype(np.uint16) for _ in range(total)]
staging = os.path.join(work, "staging")
os.makedirs(staging)
for n, v in enumerate(volumes):
    mosaic_fixtures.make_mosaic(template, v, n + 1, os.path.join(staging, "%06d.dcm" % (n + 1)))

# --- Watched folder ------------------------------------------------------------------------
export = os.path.join(work, "export")
os.makedirs(export)
record = os.path.join(work, "folder-session")
process = receive("folder:%s?gap_wait=%g" % (export, gap_wait), record, total)
time.sleep(1.0)
complete = {}
for n in range(total):
    name = "%06d.dcm" % (n + 1)
    shutil.copy(os.path.join(staging, name), os.path.join(export, "." + name + ".part"))
    os.rename(os.path.join(export, "." + name + ".part"), os.path.join(export, name))
    complete[n + 1] = time.monotonic()
    time.sleep(args.interval)
summary = finish(process)
by_index = {v["index"]: v for v in summary["volumes"]}
steady = sorted(complete)[startup:]
folder_ms = [1e3 * (by_index[i]["delivered_monotonic_s"] - complete[i]) for i in steady]
folder_decode_ms = [1e3 * (by_index[i]["arrival_monotonic_s"] - complete[i]) for i in steady]
first_ms = 1e3 * (by_index[1]["delivered_monotonic_s"] - complete[1])

# --- OpenIGTLink ---------------------------------------------------------------------------
run = os.path.join(work, "run.nii")
nibabel.save(nibabel.Nifti1Image(np.stack([v.astype(np.int16) for v in volumes[:args.volumes]], axis=3), np.diag([3.25, 3.25, 3.6, 1])),
             run)
with socket.socket() as s:
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
record = os.path.join(work, "igtl-session")
process = receive("igtl://127.0.0.1:%d" % port, record, args.volumes)
time.sleep(1.0)
sent = subprocess.run([neuroglow, "send-igtl", run, "--port", str(port), "--tr", str(args.interval)],
                      check=True, capture_output=True, text=True)
sent_at = json.loads(sent.stdout)["sent_monotonic_s"]
summary_igtl = finish(process)
igtl_ms = [1e3 * (v["delivered_monotonic_s"] - sent_at[v["index"]]) for v in summary_igtl["volumes"]]

# --- Peer: dcm2niix per file ---------------------------------------------------------------
peer_ms = []
out = os.path.join(work, "dcm2niix")
os.makedirs(out)
for n in range(args.volumes):
    begin = time.monotonic()
    subprocess.run(["dcm2niix", "-s", "y", "-o", out, "-f", "v%06d" % n, os.path.join(staging, "%06d.dcm" % (n + 1))],
                   check=True, capture_output=True)
    peer_ms.append(1e3 * (time.monotonic() - begin))

results = {
    "machine": machine(),
    "volumes": args.volumes, "interval_s": args.interval, "grid": [64, 64, 22],
    "folder_mosaic_delivered": stats(folder_ms),
    "folder_mosaic_decoded": stats(folder_decode_ms),
    "folder_first_volume_ms": first_ms,
    "igtl_delivered": stats(igtl_ms),
    "peer_dcm2niix_per_file": stats(peer_ms),
    "startup_volumes_not_in_statistics": startup,
    "all_recorded": summary["recorded"] == total and summary_igtl["recorded"] == args.volumes,
    "target_median_ms": 20.0,
}
json.dump(results, open(os.path.join(here, "results.json"), "w"), indent=2)

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
fig, ax = plt.subplots(figsize=(7, 4))
for values, label in ((folder_ms, "NeuroGlow: mosaic file renamed -> delivered (recorded)"),
                      (igtl_ms, "NeuroGlow: IGTL message sent -> delivered (recorded)"),
                      (peer_ms, "dcm2niix: one mosaic file converted")):
    x = np.sort(values)
    ax.plot(x, np.arange(1, x.size + 1) / x.size, label=label)
ax.axvline(20, color="grey", linestyle=":", label="target median 20 ms")
ax.set_xscale("log")
ax.set_xlabel("latency per 64x64x22 volume (ms)")
ax.set_ylabel("fraction of volumes")
ax.set_title("Intake latency, %d volumes, %s" % (args.volumes, results["machine"]["cpu"][:40]), fontsize=9)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(here, "latency.png"), dpi=110)


def row(name, s):
    return "| %s | %.1f | %.1f | %.1f |" % (name, s["median_ms"], s["p99_ms"], s["max_ms"])


m = results["machine"]
verdict = lambda s: "met" if s["median_ms"] <= 20 else "missed by %.1fx" % (s["median_ms"] / 20)
md = [
    "# Intake latency (`run_benchmark.py`)",
    "",
    "Machine: %s, %d cores, %s. Peer: %s. %d volumes of 64x64x22, one every %.2f s." % (
        m["cpu"], m["cores"], m["system"], m["peers"]["dcm2niix"], args.volumes, args.interval),
    "",
    "| path (ms per volume) | median | p99 | max |",
    "|---|---|---|---|",
    row("mosaic renamed into the watched folder -> delivered, recorded with fsync", results["folder_mosaic_delivered"]),
    row("  of which: renamed -> decoded (inotify, read, structure check, GDCM, un-mosaic)", results["folder_mosaic_decoded"]),
    row("IGTL IMAGE sent -> delivered, recorded with fsync", results["igtl_delivered"]),
    row("peer: dcm2niix converting one mosaic file", results["peer_dcm2niix_per_file"]),
    "",
    "Target <= 20 ms median: folder %s, IGTL %s. Every volume recorded: %s." % (
        verdict(results["folder_mosaic_delivered"]), verdict(results["igtl_delivered"]), results["all_recorded"]),
    "The first folder volume is held for gap_wait (2 s) by design, in case a lower acquisition",
    "is still on its way: %.0f ms. At one volume per %.2f s the %d volumes written during that hold" % (first_ms, args.interval, startup),
    "queue behind it; the folder statistics are over the %d volumes after them (at a real TR of" % args.volumes,
    "2 s the hold delays only the first volume).",
    "",
    "![latency](latency.png)",
]
open(os.path.join(here, "results.md"), "w").write("\n".join(md) + "\n")
print("\n".join(md))
shutil.rmtree(work)
