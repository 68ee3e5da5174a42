#!/usr/bin/python3
"""End-to-end latency of the live pipeline: a simulated 120-volume motor run (Colin27 T1,
64x64x22 at 3.75 mm, TR 2 s) replayed at the scanner's pace into `neuroglow session
--headless`, which records, motion-corrects, windows (80 s), computes the CCA map and
updates its glow (AE) for every volume. From its timings.jsonl: arrival -> displayed
(the status snapshot the views draw from carries the new map and glow) per volume, median
and p99, with the stage breakdown; the pre-live steps (co-registration, AL) apart.

No real-time fMRI peer is installable here (OpenNFT, MURFI, AFNI's realtime plugin and
Turbo-BrainVoyager are not in Debian); the reference figure is the seed paper's ~2 s per
volume. Target: <= 0.3 s median. Headless: the frame itself is drawn by the render view on
its next render (the glow mapper's frame time is in Testing/Benchmarks/rendering).

Writes results.json, results.md and stages.png next to this script and prints what it
measured. Usage: run_benchmark.py [--neuroglow PATH] [--data DIR] [--volumes N] [--speed S]
"""
import argparse
import json
import os
import platform
import shutil
import subprocess
import tempfile

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser()
parser.add_argument("--neuroglow", default=os.path.join(here, "..", "..", "..", "build", "Logic", "CLI", "neuroglow"))
parser.add_argument("--data", default=os.path.expanduser("~/.cache/neuroglow/data"))
parser.add_argument("--volumes", type=int, default=120)
parser.add_argument("--speed", type=float, default=1.0, help="replay speed (1: the TR of 2 s)")
args = parser.parse_args()
neuroglow = os.path.abspath(args.neuroglow)
work = tempfile.mkdtemp(prefix="neuroglow-session-bench-")

sim = os.path.join(work, "sim")
subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % args.data, "--atlas", "%s/aal.nii.gz" % args.data,
                "--labels", "Precentral_L,Precentral_R", "--out", sim, "--volumes", str(args.volumes),
                "--cnr", "2", "--quiet"], check=True)
out = os.path.join(work, "session")
printed = subprocess.run([neuroglow, "session", "--headless", "--source",
                          "replay:%s?speed=%g" % (os.path.join(sim, "run.nii.gz"), args.speed),
                          "--t1", "%s/ch2.nii.gz" % args.data, "--period", "40", "--out", out],
                         check=True, capture_output=True, text=True)
summary = json.loads(printed.stdout)
timings = [json.loads(l) for l in open(os.path.join(out, "timings.jsonl"))]
first = timings[0]
live = [t for t in timings[1:] if "displayed_s" in t]
latency = np.array([1e3 * (t["displayed_s"] - t["arrival_s"]) for t in live])
wait = np.array([1e3 * (t["processing_started_s"] - t["arrival_s"]) for t in live])
stages = {k: np.array([t["ms"][k] for t in live]) for k in ("motion", "realign", "window", "map", "illumination")}
caught_up = next((t["index"] for t in timings[1:] if "displayed_s" in t), None)
# The glow starts once the 80 s window is full (40 volumes at TR 2 s); before that the map
# is computed but nothing is shown, so AE has nothing to do: the headline is after that.
full_from = 40
steady = [t for t in live if t["index"] >= full_from]
steady_latency = np.array([1e3 * (t["displayed_s"] - t["arrival_s"]) for t in steady])


def describe(values):
    return {"median_ms": float(np.median(values)), "p99_ms": float(np.percentile(values, 99)),
            "max_ms": float(values.max())} if len(values) else None


cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
results = {
    "machine": {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform()},
    "volumes": args.volumes, "speed": args.speed, "tr_s": 2.0, "grid": [64, 64, 22],
    "received": summary["received"], "recorded": summary["recorded"], "processed": summary["processed"],
    "maps": summary["maps"], "maps_skipped_catching_up": summary["maps_skipped_catching_up"],
    "pre_live_s": first["processed_s"] - first["arrival_s"],
    "first_live_acquisition": caught_up,
    "arrival_to_displayed_all_maps": describe(latency),
    "arrival_to_displayed_window_full": describe(steady_latency),
    "queue_wait": describe(wait),
    "stages": {k: describe(v) for k, v in stages.items()},
    "target_median_ms": 300.0,
    "paper_s": 2.0,
}
json.dump(results, open(os.path.join(here, "results.json"), "w"), indent=2)

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
fig, ax = plt.subplots(figsize=(8, 4))
indices = [t["index"] for t in live]
bottom = np.zeros(len(live))
for name in ("motion", "realign", "window", "map", "illumination"):
    ax.bar(indices, stages[name], bottom=bottom, label=name, width=0.9)
    bottom += stages[name]
ax.plot(indices, latency, "k.", markersize=3, label="arrival -> displayed")
ax.axhline(300, color="grey", linestyle=":", label="target 300 ms")
ax.set_yscale("log")
ax.set_xlabel("acquisition")
ax.set_ylabel("ms")
ax.set_title("Live session, %d volumes at TR %.1f s (replay x%g), %s" % (args.volumes, 2.0 / args.speed, args.speed, cpu[:30]),
             fontsize=9)
ax.legend(fontsize=7, ncol=3)
fig.tight_layout()
fig.savefig(os.path.join(here, "stages.png"), dpi=110)

s = results["arrival_to_displayed_window_full"] or results["arrival_to_displayed_all_maps"]
verdict = "met" if s["median_ms"] <= 300 else "missed by %.1fx" % (s["median_ms"] / 300)
md = [
    "# Live session latency (`run_benchmark.py`)",
    "",
    "Machine: %s, %d cores, %s. %d volumes of 64x64x22, TR 2 s, replayed at x%g; CCA, window 80 s, AE on Colin27." % (
        cpu, os.cpu_count(), platform.platform(), args.volumes, args.speed),
    "",
    "Received %d, recorded %d, processed %d; %d maps, %d volumes processed without a map while catching up." % (
        summary["received"], summary["recorded"], summary["processed"], summary["maps"],
        summary["maps_skipped_catching_up"]),
    "Pre-live (co-registration + AL, on the first volume): %.1f s; live from acquisition %s." % (
        results["pre_live_s"], caught_up),
    "",
    "| ms per volume | median | p99 | max |",
    "|---|---|---|---|",
]
for name, d in (("arrival -> displayed, window full (the map glows)", results["arrival_to_displayed_window_full"]),
                ("arrival -> displayed, every map", results["arrival_to_displayed_all_maps"]),
                ("  waiting in the queue", results["queue_wait"])) + tuple(
        ("  " + k + " (window full)", describe(np.array([t["ms"][k] for t in steady])))
        for k in ("motion", "realign", "window", "map", "illumination")):
    if d:
        md.append("| %s | %.1f | %.1f | %.1f |" % (name, d["median_ms"], d["p99_ms"], d["max_ms"]))
md += ["", "Target <= 300 ms median (arrival -> displayed, live): %s. Seed paper: about 2 s." % verdict, "",
       "![stages](stages.png)"]
open(os.path.join(here, "results.md"), "w").write("\n".join(md) + "\n")
print("\n".join(md))
shutil.rmtree(work)
