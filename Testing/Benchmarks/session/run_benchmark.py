#!/usr/bin/python3
"""Live session benchmark: arrival of a volume -> the frame showing it, on the 2010 slab and on
a modern whole-brain acquisition, measured where the user sees it.

Two simulated motor runs from the real Colin27 T1 (bilateral precentral activation, CNR 2, the
simulator's head motion): the paper's 64x64x22 slab at 3.75 mm, TR 2 s, 120 volumes, and a
whole-brain 73x88x73 grid at 2.5 mm, TR 1 s, 160 volumes. Each is replayed at its own TR
(speed 1) twice:
  - in pvbatch (live_pvbatch.py): a NeuroGlowSession with the T1 shown as a "NeuroGlow Volume"
    lit by the session, the view redrawn whenever the session publishes a new lighting (as the
    Real-time fMRI panel does). Its timings.jsonl gives per map displayed_s (the view held the
    map's glow textures and had been asked to draw them) and frame_done_s (that frame
    finished: llvmpipe, software OpenGL, ~0.5-1 s here; a GPU takes milliseconds);
  - headless (`neuroglow session --headless`): the pipeline alone; displayed_s there is when the
    lighting a view would upload is complete.
Reported per size: arrival -> displayed and -> frame done (median, p95, max) once the window is
full and the map glows, the stage times, maps superseded, and whether processing kept up (no
"catching up" after the first 5 volumes). No real-time fMRI peer is installable here (OpenNFT,
MURFI, AFNI's realtime plugin, Turbo-BrainVoyager are not Debian packages); the seed paper's
display lag was about 2 s.

Targets: slab <= 150 ms median; whole brain <= 500 ms median, p95 <= 1 TR, no catching up.
Writes results.json, results.md, latency.png, stages.png here and prints what it measured.
Usage: run_benchmark.py [--build DIR] [--data DIR] [--sizes slab,whole] [--volumes-slab N] [--volumes-whole N]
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
root = os.path.abspath(os.path.join(here, "..", "..", ".."))
parser = argparse.ArgumentParser()
parser.add_argument("--build", default=os.path.join(root, "build"))
parser.add_argument("--data", default=os.path.expanduser("~/.cache/neuroglow/data"))
parser.add_argument("--sizes", default="slab,whole")
parser.add_argument("--volumes-slab", type=int, default=120)
parser.add_argument("--volumes-whole", type=int, default=160)
parser.add_argument("--size", default="800x600", help="render view size")
args = parser.parse_args()
neuroglow = os.path.join(args.build, "Logic", "CLI", "neuroglow")
plugin = os.path.join(args.build, "lib", "paraview-5.11", "plugins", "NeuroGlow", "NeuroGlow.so")
with_xvfb = os.path.join(root, "Testing", "Scripts", "with-xvfb.sh")
t1 = os.path.join(args.data, "ch2bet.nii.gz")
work = tempfile.mkdtemp(prefix="neuroglow-session-bench-")
printed = []


def say(line):
    print(line, flush=True)
    printed.append(line)


SIZES = {
    "slab": {"label": "64x64x22 at 3.75 mm, TR 2 s", "tr": 2.0, "volumes": args.volumes_slab, "extra": [],
             "target_median_ms": 150.0},
    "whole": {"label": "73x88x73 at 2.5 mm, TR 1 s", "tr": 1.0, "volumes": args.volumes_whole,
              "extra": ["--matrix", "73,88,73", "--voxel", "2.5", "--tr", "1"], "target_median_ms": 500.0},
}


def describe(values):
    values = np.asarray(values, dtype=float)
    if not len(values):
        return None
    return {"n": int(len(values)), "median_ms": float(np.median(values)), "p95_ms": float(np.percentile(values, 95)),
            "max_ms": float(values.max())}


def analyse(folder, tr):
    timings = [json.loads(l) for l in open(os.path.join(folder, "timings.jsonl"))]
    window_volumes = int(round(80.0 / tr))
    full = [t for t in timings if t.get("map") and t["index"] >= window_volumes - 1]
    shown = [t for t in full if "displayed_s" in t]
    log = open(os.path.join(folder, "session.log")).read().splitlines()
    behind = [l for l in log if "catching up" in l and "behind" in l]
    late = [t for t in timings if t.get("catching_up") and t["index"] >= 5]
    stages = {}
    for k in ("motion", "realign", "window", "map", "mosaic", "illumination"):
        stages[k] = describe([t["ms"][k] for t in full if k in t.get("ms", {})])
    return {
        "volumes": len(timings),
        "maps_window_full": len(full),
        "maps_shown": len(shown),
        "maps_superseded": len([t for t in full if "superseded" in t]),
        "maps_not_displayed": len([t for t in full if t.get("displayed") is False]),
        "arrival_to_displayed": describe([1e3 * (t["displayed_s"] - t["arrival_s"]) for t in shown]),
        "arrival_to_frame_done": describe([1e3 * (t["frame_done_s"] - t["arrival_s"]) for t in shown
                                           if "frame_done_s" in t]),
        "arrival_to_lit": describe([1e3 * (t["lit_s"] - t["arrival_s"]) for t in full if "lit_s" in t]),
        "arrival_to_processed": describe([1e3 * (t["processed_s"] - t["arrival_s"]) for t in full]),
        "queue_wait": describe([1e3 * (t["processing_started_s"] - t["arrival_s"]) for t in full]),
        "stages": stages,
        "volumes_catching_up_after_5": len(late),
        "catching_up_log": behind[:3],
        "series": [{"index": t["index"], "displayed_ms": 1e3 * (t["displayed_s"] - t["arrival_s"]),
                    "frame_done_ms": 1e3 * (t["frame_done_s"] - t["arrival_s"]) if "frame_done_s" in t else None}
                   for t in shown],
    }


results = {"machine": {"cpu": next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo")
                                    if l.startswith("model name")), "?"),
                       "cores": os.cpu_count(), "system": platform.platform(),
                       "load_before": open("/proc/loadavg").read().split()[:3]},
           "view_size": args.size, "sizes": {}}
for name in args.sizes.split(","):
    size = SIZES[name]
    sim = os.path.join(work, name)
    subprocess.run([neuroglow, "simulate", "--t1", os.path.join(args.data, "ch2.nii.gz"), "--atlas",
                    os.path.join(args.data, "aal.nii.gz"), "--labels", "Precentral_L,Precentral_R", "--out", sim,
                    "--volumes", str(size["volumes"]), "--cnr", "2", "--quiet"] + size["extra"], check=True)
    run = os.path.join(sim, "run.nii.gz")
    entry = {"label": size["label"], "tr_s": size["tr"], "volumes": size["volumes"],
             "target_median_ms": size["target_median_ms"]}
    # Shown in a view (pvbatch), as the user sees it.
    folder = os.path.join(work, name + "-view")
    out = subprocess.run([with_xvfb, "pvbatch", os.path.join(here, "live_pvbatch.py"), plugin,
                          os.path.join(root, "Resources", "Presets"), t1, run, folder, args.size],
                         capture_output=True, text=True, timeout=3600)
    if out.returncode != 0:
        raise SystemExit("pvbatch failed:\n" + out.stdout[-2000:] + out.stderr[-2000:])
    frames = json.loads([l for l in out.stdout.splitlines() if l.startswith("{")][-1])
    entry["view"] = analyse(folder, size["tr"])
    entry["view"]["render_calls"] = frames["frames"]
    entry["view"]["render_s"] = describe(1e3 * np.array(frames["frame_s"]))
    # Headless: the pipeline alone.
    folder = os.path.join(work, name + "-headless")
    subprocess.run([neuroglow, "session", "--headless", "--source", "replay:%s?speed=1" % run, "--t1", t1,
                    "--period", "40", "--out", folder], check=True, capture_output=True, text=True)
    entry["headless"] = analyse(folder, size["tr"])
    results["sizes"][name] = entry
    for mode in ("view", "headless"):
        r = entry[mode]
        d, f = r["arrival_to_displayed"], r["arrival_to_frame_done"]
        say("%s %-8s maps %d (shown %d, superseded %d); arrival->displayed median %.0f p95 %.0f max %.0f ms%s; "
            "catching up after 5: %d" % (name, mode, r["maps_window_full"], r["maps_shown"], r["maps_superseded"],
                                          d["median_ms"], d["p95_ms"], d["max_ms"],
                                          "; ->frame done median %.0f p95 %.0f ms" % (f["median_ms"], f["p95_ms"])
                                          if f else "", r["volumes_catching_up_after_5"]))
        say("   stages (median ms): " + ", ".join("%s %.1f" % (k, v["median_ms"]) for k, v in r["stages"].items() if v))
results["machine"]["load_after"] = open("/proc/loadavg").read().split()[:3]
json.dump(results, open(os.path.join(here, "results.json"), "w"), indent=2)

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
fig, axes = plt.subplots(1, len(results["sizes"]), figsize=(6 * len(results["sizes"]), 4), squeeze=False)
for ax, (name, entry) in zip(axes[0], results["sizes"].items()):
    for mode, style in (("view", "o"), ("headless", "x")):
        series = entry[mode]["series"]
        ax.plot([s["index"] for s in series], [s["displayed_ms"] for s in series], style, markersize=3,
                label="%s: arrival -> displayed" % mode)
    frame = [s for s in entry["view"]["series"] if s["frame_done_ms"] is not None]
    ax.plot([s["index"] for s in frame], [s["frame_done_ms"] for s in frame], ".", markersize=2,
            label="view: arrival -> frame done (llvmpipe)")
    ax.axhline(entry["target_median_ms"], color="grey", linestyle=":", label="target (median)")
    ax.axhline(1000 * entry["tr_s"], color="red", linestyle=":", label="1 TR")
    ax.set_yscale("log")
    ax.set_xlabel("acquisition")
    ax.set_ylabel("ms")
    ax.set_title(entry["label"], fontsize=9)
    ax.legend(fontsize=6)
fig.tight_layout()
fig.savefig(os.path.join(here, "latency.png"), dpi=110)

fig, ax = plt.subplots(figsize=(8, 3.5))
names = ["motion", "realign", "window", "map", "mosaic", "illumination"]
labels = []
for n, (name, entry) in enumerate(results["sizes"].items()):
    left = 0.0
    for k, colour in zip(names, plt.cm.tab10.colors):
        v = entry["headless"]["stages"].get(k)
        width = v["median_ms"] if v else 0.0
        ax.barh(n, width, left=left, color=colour, label=k if n == 0 else None)
        left += width
    labels.append(entry["label"])
ax.set_yticks(range(len(labels)))
ax.set_yticklabels(labels, fontsize=8)
ax.set_xlabel("median ms per volume, window full (illumination runs on its own thread, pipelined)")
ax.legend(fontsize=7, ncol=6)
fig.tight_layout()
fig.savefig(os.path.join(here, "stages.png"), dpi=110)

md = ["# Live session latency (`run_benchmark.py`)", "",
      "Machine: %s, %d cores, %s; load %s before, %s after. View %s, Mesa llvmpipe (software OpenGL)." % (
          results["machine"]["cpu"], results["machine"]["cores"], results["machine"]["system"],
          "/".join(results["machine"]["load_before"]), "/".join(results["machine"]["load_after"]), args.size), "",
      "Per map once the window is full (ms). *view*: pvbatch, the NeuroGlow Volume shown and redrawn on each "
      "new lighting; *headless*: the pipeline alone (displayed = lit).", "",
      "| run | mode | maps | superseded | arrival -> displayed median / p95 / max | -> frame done median / p95 "
      "| catching up after 5 | target |", "|---|---|---|---|---|---|---|---|"]
for name, entry in results["sizes"].items():
    for mode in ("view", "headless"):
        r = entry[mode]
        d, f = r["arrival_to_displayed"], r["arrival_to_frame_done"]
        verdict = ""
        if mode == "view":
            ok = d["median_ms"] <= entry["target_median_ms"]
            if name == "whole":
                ok = ok and d["p95_ms"] <= 1000 * entry["tr_s"] and r["volumes_catching_up_after_5"] == 0
            verdict = "met" if ok else "missed (median %.1fx)" % (d["median_ms"] / entry["target_median_ms"])
        md.append("| %s | %s | %d | %d | %.0f / %.0f / %.0f | %s | %d | %s |" % (
            entry["label"], mode, r["maps_window_full"], r["maps_superseded"], d["median_ms"], d["p95_ms"],
            d["max_ms"], "%.0f / %.0f" % (f["median_ms"], f["p95_ms"]) if f else "-",
            r["volumes_catching_up_after_5"], verdict))
md += ["", "Stage medians (ms, headless, window full):", ""]
for name, entry in results["sizes"].items():
    md.append("- %s: " % entry["label"] + ", ".join(
        "%s %.1f" % (k, v["median_ms"]) for k, v in entry["headless"]["stages"].items() if v))
md += ["", "Targets: slab <= 150 ms median; whole brain <= 500 ms median, p95 <= 1 TR, no catching up after the "
       "first 5 volumes. Seed paper: about 2 s.", "", "![latency](latency.png)", "", "![stages](stages.png)"]
open(os.path.join(here, "results.md"), "w").write("\n".join(md) + "\n")
open(os.path.join(here, "printed.log"), "w").write("\n".join(printed) + "\n")
print("\n".join(md))
shutil.rmtree(work)
