#!/usr/bin/python3
"""Neurofeedback benchmark: arrival of a volume -> its feedback value sent, one message per
acquisition over a long replay, and how well the value tracks the truth.

Simulated motor runs from the real Colin27 T1 (bilateral precentral activation, CNR 1, the
simulator's head motion, two dropped acquisitions and two spikes): the paper's 64x64x22 slab at
3.75 mm (TR 1 s here, the issue's 1000 volumes) and a modern whole-brain 73x88x73 grid at
2.5 mm, TR 1 s. Each is written as a folder of 3D volumes (the dropped ones absent, as a
scanner's export would leave them) and replayed at `--speed` x its TR by `neuroglow session
--headless` with the simulated activation as the target ROI (--roi, a mask on the fMRI grid)
and `--feedback udp://127.0.0.1:PORT`; a UDP client here counts what arrives.
Reported per size: messages received against acquisitions (none lost, none repeated, in
order, the dropped ones flagged "missing"), arrival -> sent (median, p95, max; from the
session's own clock, the lines' arrival_s and sent_s), the map's arrival -> displayed in the
same run (the glow, which the value does not wait for), and r between the value and the
expected response. No neurofeedback peer is installable here (OpenNFT, MURFI, AFNI's
real-time plugin and Turbo-BrainVoyager are not Debian packages).
Targets (issue 21): arrival -> sent <= 50 ms median; one message per volume, none lost or
repeated; r >= 0.8 at CNR 1.
Writes results.json, results.md and latency.png here and prints what it measured.
Usage: run_benchmark.py [--build DIR] [--data DIR] [--sizes slab,whole] [--volumes-slab N]
                        [--volumes-whole N] [--speed X]
"""
import argparse
import json
import os
import platform
import shutil
import socket
import subprocess
import tempfile
import threading
from math import gamma

import nibabel
import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.abspath(os.path.join(here, "..", "..", ".."))
parser = argparse.ArgumentParser()
parser.add_argument("--build", default=os.path.join(root, "build"))
parser.add_argument("--data", default=os.path.expanduser("~/.cache/neuroglow/data"))
parser.add_argument("--sizes", default="slab,whole")
parser.add_argument("--volumes-slab", type=int, default=1000)
parser.add_argument("--volumes-whole", type=int, default=300)
parser.add_argument("--speed", type=float, default=2.0, help="replay speed (x the TR)")
args = parser.parse_args()
neuroglow = os.path.join(args.build, "Logic", "CLI", "neuroglow")
work = tempfile.mkdtemp(prefix="neuroglow-feedback-bench-")
printed = []


def say(line):
    print(line, flush=True)
    printed.append(line)


SIZES = {
    "slab": {"label": "64x64x22 at 3.75 mm", "volumes": args.volumes_slab, "extra": []},
    "whole": {"label": "73x88x73 at 2.5 mm", "volumes": args.volumes_whole,
              "extra": ["--matrix", "73,88,73", "--voxel", "2.5"]},
}
TR = 1.0


def expected_response(times):
    hrf_t = np.arange(0, 32, 0.1)
    hrf = hrf_t ** 5 * np.exp(-hrf_t) / gamma(6) - hrf_t ** 15 * np.exp(-hrf_t) / gamma(16) / 6
    fine = np.arange(0, max(times) + 40, 0.1)
    response = np.convolve(((fine % 40.0) < 20.0).astype(float), hrf)[:len(fine)]
    return np.interp(times, fine, response)


def run_size(name):
    spec = SIZES[name]
    sim = os.path.join(work, name)
    subprocess.run([neuroglow, "simulate", "--t1", os.path.join(args.data, "ch2.nii.gz"), "--atlas",
                    os.path.join(args.data, "aal.nii.gz"), "--labels", "Precentral_L,Precentral_R", "--out", sim,
                    "--volumes", str(spec["volumes"]), "--tr", str(TR), "--cnr", "1", "--drop", "2", "--spikes", "2",
                    "--quiet"] + spec["extra"], check=True)
    run = nibabel.load(os.path.join(sim, "run.nii.gz"))
    rows = [l.rstrip("\n").split("\t") for l in open(os.path.join(sim, "truth", "volumes.tsv"))][1:]
    acquisition_of = [int(r[1]) for r in rows]
    folder = os.path.join(sim, "volumes")
    os.makedirs(folder)
    frames = np.asarray(run.dataobj)  # once: slicing a .nii.gz proxy decompresses it every time
    for v, a in enumerate(acquisition_of):
        nibabel.save(nibabel.Nifti1Image(frames[..., v], run.affine, run.header),
                     os.path.join(folder, "vol_%05d.nii" % a))
    truth = nibabel.load(os.path.join(sim, "truth", "activation.nii.gz"))
    mask = os.path.join(sim, "motor.nii.gz")
    nibabel.save(nibabel.Nifti1Image((truth.get_fdata() > 0).astype(np.uint8), truth.affine), mask)

    received = []
    receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    receiver.bind(("127.0.0.1", 0))
    receiver.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
    receiver.settimeout(0.5)
    stop = threading.Event()

    def listen():
        while not stop.is_set():
            try:
                received.append(json.loads(receiver.recv(65536).decode()))
            except socket.timeout:
                pass

    listener = threading.Thread(target=listen)
    listener.start()
    out = os.path.join(sim, "session")
    session = subprocess.run([neuroglow, "session", "--headless", "--source",
                              "replay:%s?speed=%g&tr=%g" % (folder, args.speed, TR), "--t1",
                              os.path.join(args.data, "ch2.nii.gz"), "--period", "40", "--out", out,
                              "--roi", mask + ",motor", "--feedback",
                              "udp://127.0.0.1:%d" % receiver.getsockname()[1]],
                             capture_output=True, text=True)
    stop.set()
    listener.join()
    if session.returncode != 0:
        raise SystemExit(session.stderr)
    indices = [m["index"] for m in received]
    expected_indices = list(range(acquisition_of[0], acquisition_of[-1] + 1))
    dropped = sorted(set(expected_indices) - set(acquisition_of))
    used = [m for m in received if m["raw"] is not None]
    latency = np.array([1e3 * (m["sent_s"] - m["arrival_s"]) for m in received if m["arrival_s"] is not None])
    # Before the live phase the T1's brain is extracted and the first volume co-registered
    # (several seconds): the volumes that arrive meanwhile wait. After the first minute the
    # backlog is long gone; that is the figure a subject in a long run sees.
    steady = np.array([1e3 * (m["sent_s"] - m["arrival_s"]) for m in received
                       if m["arrival_s"] is not None and m["arrival_s"] > 60.0 / args.speed])
    r = float(np.corrcoef([m["value"] for m in used], expected_response([m["acquisition_s"] for m in used]))[0, 1])
    timings = [json.loads(l) for l in open(os.path.join(out, "timings.jsonl"))]
    glow = np.array([1e3 * (t["displayed_s"] - t["arrival_s"]) for t in timings if "displayed_s" in t])
    result = {
        "size": spec["label"], "acquisitions": len(expected_indices), "volumes_sent_by_scanner": len(acquisition_of),
        "messages": len(received), "in_order_once_each": indices == expected_indices,
        "lost": len(set(expected_indices) - set(indices)), "repeated": len(indices) - len(set(indices)),
        "dropped": dropped, "dropped_flagged_missing": all("missing" in m["flags"] for m in received
                                                           if m["index"] in dropped),
        "flag_counts": {f: sum(f in m["flags"] for m in received) for f in
                        sorted({f for m in received for f in m["flags"]})},
        "arrival_to_sent_ms": {"median": float(np.median(latency)), "p95": float(np.percentile(latency, 95)),
                               "max": float(latency.max())},
        "arrival_to_sent_ms_after_first_minute": {"median": float(np.median(steady)),
                                                  "p95": float(np.percentile(steady, 95)),
                                                  "max": float(steady.max())},
        "map_arrival_to_displayed_ms": {"median": float(np.median(glow)), "p95": float(np.percentile(glow, 95))}
        if len(glow) else None,
        "r_with_expected_response": r, "volumes_used_for_r": len(used),
    }
    say("%s: %d messages for %d acquisitions (in order once each: %s; lost %d, repeated %d; dropped %s flagged "
        "missing: %s)" % (name, result["messages"], result["acquisitions"], result["in_order_once_each"],
                          result["lost"], result["repeated"], dropped, result["dropped_flagged_missing"]))
    say("%s: arrival -> sent median %.1f ms, p95 %.1f ms, max %.1f ms; the map's arrival -> displayed median %s ms"
        % (name, result["arrival_to_sent_ms"]["median"], result["arrival_to_sent_ms"]["p95"],
           result["arrival_to_sent_ms"]["max"],
           "%.0f" % result["map_arrival_to_displayed_ms"]["median"] if len(glow) else "n/a"))
    say("%s: after the run's first minute: arrival -> sent median %.1f ms, p95 %.1f ms, max %.1f ms" % (
        name, result["arrival_to_sent_ms_after_first_minute"]["median"],
        result["arrival_to_sent_ms_after_first_minute"]["p95"], result["arrival_to_sent_ms_after_first_minute"]["max"]))
    say("%s: r with the expected response %.3f over %d volumes; flags %s" % (name, r, len(used),
                                                                            result["flag_counts"]))
    return result, steady, glow


results, curves = {}, {}
say("machine: %s, %d cores, load average before %.2f; replay at %gx TR (TR %g s)" % (
    platform.platform(), os.cpu_count(), os.getloadavg()[0], args.speed, TR))
for size in args.sizes.split(","):
    results[size], latency, glow = run_size(size)
    curves[size] = (latency, glow)
results["machine"] = {"platform": platform.platform(), "cores": os.cpu_count(), "speed": args.speed}
json.dump(results, open(os.path.join(here, "results.json"), "w"), indent=2)
with open(os.path.join(here, "results.md"), "w") as md:
    md.write("| size | messages / acquisitions | lost | repeated | arrival -> sent median / p95 / max (ms) "
             "| the same after the first minute | map arrival -> displayed median (ms) | r |\n"
             "|---|---|---|---|---|---|---|---|\n")
    for size in args.sizes.split(","):
        x = results[size]
        y = x["arrival_to_sent_ms_after_first_minute"]
        md.write("| %s | %d / %d | %d | %d | %.1f / %.1f / %.1f | %.1f / %.1f / %.1f | %s | %.3f |\n" % (
            x["size"], x["messages"], x["acquisitions"], x["lost"], x["repeated"], x["arrival_to_sent_ms"]["median"],
            x["arrival_to_sent_ms"]["p95"], x["arrival_to_sent_ms"]["max"], y["median"], y["p95"], y["max"],
            "%.0f" % x["map_arrival_to_displayed_ms"]["median"] if x["map_arrival_to_displayed_ms"] else "n/a",
            x["r_with_expected_response"]))
    md.write("\n```\n" + "\n".join(printed) + "\n```\n")
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
fig, axes = plt.subplots(1, len(curves), figsize=(6 * len(curves), 4), squeeze=False)
for ax, (size, (latency, glow)) in zip(axes[0], curves.items()):
    ax.hist(latency, bins=50, color="tab:orange", label="feedback: arrival -> sent (after the first minute)")
    ax.axvline(50, color="k", linestyle="--", label="target 50 ms")
    ax.set_title(SIZES[size]["label"])
    ax.set_xlabel("ms")
    ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(here, "latency.png"), dpi=100)
shutil.rmtree(work)
