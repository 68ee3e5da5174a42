#!/usr/bin/env python3
"""Rendering benchmark: frame time at 800x600 on Colin27, orbiting, in one run, for the glow
mapper (LAO + emission, LAO only, plain) against VTK's GPU ray caster as ParaView uses it
(plain, shaded, volumetric shadows), in two harnesses:
  A. `neuroglow render`: both mappers are the same VTK class with the same fixed sample
     distance (1 mm) and no automatic adjustment (the controlled comparison);
  B. ParaView itself (pvbatch): the "NeuroGlow Volume" against the stock "Volume"
     representation, as the GUI draws them (ParaView chooses the sample distances).
Writes results.md, results.json, frame_times.png, four_renderings.png and printed.log next
to this script. Targets: LAO + emission <= 1.2x the shaded stock mapper, >= 5x faster than
its volumetric shadows.
Rerun: NEUROGLOW_DATA=~/.cache/neuroglow/data /usr/bin/python3 Testing/Benchmarks/rendering/run_benchmark.py
(NEUROGLOW_BUILD: the build folder, default ./build; NEUROGLOW_BENCH_FRAMES, _SHADOW_FRAMES, _ROUNDS.)
"""
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy  # noqa: E402
from PIL import Image, ImageDraw  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(os.path.dirname(here)))
sys.path.insert(0, os.path.join(root, "Testing", "Scripts"))
from neuroglow_fixtures import simulated_motor_activity  # noqa: E402
build = os.environ.get("NEUROGLOW_BUILD", os.path.join(root, "build"))
data = os.environ.get("NEUROGLOW_DATA", os.path.expanduser("~/.cache/neuroglow/data"))
cli = os.path.join(build, "Logic", "CLI", "neuroglow")
plugin = os.path.join(build, "lib", "paraview-5.11", "plugins", "NeuroGlow", "NeuroGlow.so")
with_xvfb = os.path.join(root, "Testing", "Scripts", "with-xvfb.sh")
frames = int(os.environ.get("NEUROGLOW_BENCH_FRAMES", "12"))
shadow_frames = int(os.environ.get("NEUROGLOW_BENCH_SHADOW_FRAMES", "3"))
rounds = int(os.environ.get("NEUROGLOW_BENCH_ROUNDS", "2"))
t1 = os.path.join(data, "ch2bet.nii.gz")
log_lines = []


def say(line):
    print(line, flush=True)
    log_lines.append(line)


for needed in (cli, plugin, t1, os.path.join(data, "aal.nii.gz")):
    if not os.path.exists(needed):
        sys.exit("run_benchmark: %s is missing (build first; data: Testing/Data/fetch-data.sh)" % needed)

# The activity: the simulated motor run's truth on its EPI grid, scaled to 0.6.
work = tempfile.mkdtemp(prefix="neuroglow-render-bench-")
activity, xfm, _ = simulated_motor_activity(cli, data, work)

machine = {
    "cpu": next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?"),
    "cores": os.cpu_count(),
    "system": platform.platform(),
}
say("machine: %s, %d cores, %s" % (machine["cpu"], machine["cores"], machine["system"]))

MODES = ["neuroglow_lao_emission", "neuroglow_lao", "neuroglow_plain", "paraview_plain", "paraview_shaded",
         "paraview_shadows"]
LABELS = {"neuroglow_lao_emission": "NeuroGlow\nLAO + emission", "neuroglow_lao": "NeuroGlow\nLAO only",
          "neuroglow_plain": "NeuroGlow\nplain", "paraview_plain": "stock\nplain",
          "paraview_shaded": "stock\nshaded", "paraview_shadows": "stock\nvol. shadows"}

# Harness A: one `neuroglow render` process per mode and round, all under one Xvfb.
CLI_ARGS = {
    "neuroglow_lao_emission": ["--activity", activity, "--xfm", xfm],
    "neuroglow_lao": [],
    "neuroglow_plain": ["--no-lao", "--no-shade"],
    "paraview_plain": ["--mapper", "vtk", "--no-shade"],
    "paraview_shaded": ["--mapper", "vtk"],
    "paraview_shadows": ["--mapper", "vtk", "--shadow-reach", "0.5", "--scattering-blending", "1"],
}
script = os.path.join(work, "cli_modes.sh")
with open(script, "w") as sh:
    for r in range(rounds):
        for mode in MODES:
            n = shadow_frames if mode == "paraview_shadows" else frames
            sh.write("echo '#%d %s'\n" % (r, mode))
            sh.write(" ".join([cli, "render", "--t1", t1, "--size", "800x600", "--zoom", "1.3", "--frames", str(n),
                               "--out", os.path.join(work, "cli_%s.png" % mode)] + CLI_ARGS[mode]) + "\n")
run = subprocess.run([with_xvfb, "bash", "-e", script], capture_output=True, text=True)
if run.returncode != 0:
    sys.exit("run_benchmark: neuroglow render failed:\n%s" % run.stderr[-3000:])
cli_records = []
chunks = run.stdout.split("#")[1:]
for chunk in chunks:
    head, _, body = chunk.partition("\n")
    r, mode = head.split(" ", 1)
    report = json.loads(body)
    cli_records.append({"round": int(r), "mode": mode, "first_frame_s": report["first_frame_s"],
                        "median_s": report["median_frame_s"], "mean_s": report["mean_frame_s"],
                        "frames": report["frames"]})
    say("A round %s %-24s first frame %6.3f s, median %.3f s, mean %.3f s over %d frames" % (
        r, mode, report["first_frame_s"], report["median_frame_s"], report["mean_frame_s"], report["frames"]))

# Harness B: ParaView (pvbatch).
command = [with_xvfb, "pvbatch", os.path.join(here, "frames_pvbatch.py"), plugin, os.path.join(root, "Resources", "Presets"),
           t1, activity, xfm, work, str(frames), str(shadow_frames), str(rounds)]
run = subprocess.run(command, capture_output=True, text=True)
pv_records = []
for line in run.stdout.splitlines():
    if line.startswith("{"):
        record = json.loads(line)
        if "opengl" in record:
            machine["opengl"] = record["opengl"]
            say("opengl: %s" % "; ".join(record["opengl"]))
        else:
            pv_records.append(record)
            say("B round %d %-24s first frame %6.3f s%s, frames (s): %s" % (
                record["round"], record["mode"], record["first_frame_s"],
                ", lit after %.3f s" % record["lit_s"] if record.get("lit_s") is not None else "",
                " ".join("%.3f" % t for t in record["frame_s"])))
if run.returncode != 0 or not pv_records:
    sys.exit("run_benchmark: pvbatch failed (%d):\n%s" % (run.returncode, run.stderr[-3000:]))

cli_summary, pv_summary = {}, {}
for mode in MODES:
    rows = [r for r in cli_records if r["mode"] == mode]
    cli_summary[mode] = {"median_s": statistics.median(r["median_s"] for r in rows),
                         "per_round_median_s": [r["median_s"] for r in rows],
                         "first_frame_s": [r["first_frame_s"] for r in rows]}
    times = [t for r in pv_records if r["mode"] == mode for t in r["frame_s"]]
    pv_summary[mode] = {"median_s": statistics.median(times), "mean_s": statistics.mean(times), "min_s": min(times),
                        "max_s": max(times), "frames": len(times),
                        "first_frame_s": [r["first_frame_s"] for r in pv_records if r["mode"] == mode],
                        "lit_s": [r["lit_s"] for r in pv_records if r["mode"] == mode and r.get("lit_s") is not None]}

verdicts = {}
for name, table in (("A", cli_summary), ("B", pv_summary)):
    ours, shaded, shadows = (table[m]["median_s"] for m in ("neuroglow_lao_emission", "paraview_shaded", "paraview_shadows"))
    ratio, speedup = ours / shaded, shadows / ours
    verdicts[name] = {"ours_s": ours, "ratio_to_shaded": ratio, "speedup_over_shadows": speedup,
                      "ratio_verdict": "met" if ratio <= 1.2 else "missed by %.2fx" % (ratio / 1.2),
                      "speedup_verdict": "met" if speedup >= 5 else "missed by %.2fx" % (5 / speedup)}
    say("harness %s: NeuroGlow LAO + emission %.3f s/frame = %.2fx the stock mapper shaded (target <= 1.2x: %s), "
        "%.1fx faster than its volumetric shadows (target >= 5x: %s)" % (
            name, ours, ratio, verdicts[name]["ratio_verdict"], speedup, verdicts[name]["speedup_verdict"]))

json.dump({"machine": machine, "frames": frames, "shadow_frames": shadow_frames, "rounds": rounds,
           "cli_records": cli_records, "cli_summary": cli_summary, "paraview_records": pv_records,
           "paraview_summary": pv_summary, "verdicts": verdicts},
          open(os.path.join(here, "results.json"), "w"), indent=2)

figure, axis = plt.subplots(figsize=(10, 4.8))
x = numpy.arange(len(MODES))
for offset, table, label, colour in ((-0.2, cli_summary, "A: neuroglow render (1 mm steps)", "#e07020"),
                                     (0.2, pv_summary, "B: ParaView (pvbatch)", "#4070b0")):
    values = [table[m]["median_s"] * 1000 for m in MODES]
    bars = axis.bar(x + offset, values, 0.4, label=label, color=colour)
    for bar, v in zip(bars, values):
        axis.text(bar.get_x() + bar.get_width() / 2, v, "%.0f" % v, ha="center", va="bottom", fontsize=7)
axis.set_xticks(x)
axis.set_xticklabels([LABELS[m] for m in MODES], fontsize=8)
axis.set_yscale("log")
axis.set_ylabel("median frame time, ms (log)")
axis.set_title("800x600, Colin27 brain (181x217x181), orbit, Mesa llvmpipe, %d cores" % machine["cores"])
axis.legend(fontsize=8)
figure.tight_layout()
figure.savefig(os.path.join(here, "frame_times.png"), dpi=110)

four = ["neuroglow_lao_emission", "paraview_plain", "paraview_shaded", "paraview_shadows"]
captions = ["NeuroGlow: LAO + emission", "stock: plain", "stock: shaded", "stock: volumetric shadows"]
sheet = Image.new("RGB", (800, 600))
for i, (mode, caption) in enumerate(zip(four, captions)):
    tile = Image.open(os.path.join(work, "cli_%s.png" % mode)).convert("RGB").resize((400, 300))
    ImageDraw.Draw(tile).text((8, 8), "%s, %.0f ms/frame" % (caption, cli_summary[mode]["median_s"] * 1000),
                              fill=(255, 255, 255))
    sheet.paste(tile, ((i % 2) * 400, (i // 2) * 300))
sheet.save(os.path.join(here, "four_renderings.png"))

cli_rows = "\n".join("| %s | %.0f | %s | %s |" % (
    LABELS[m].replace("\n", " "), cli_summary[m]["median_s"] * 1000,
    ", ".join("%.0f" % (t * 1000) for t in cli_summary[m]["per_round_median_s"]),
    ", ".join("%.2f" % f for f in cli_summary[m]["first_frame_s"])) for m in MODES)
pv_rows = "\n".join("| %s | %.0f | %.0f | %.0f-%.0f | %d | %s | %s |" % (
    LABELS[m].replace("\n", " "), pv_summary[m]["median_s"] * 1000, pv_summary[m]["mean_s"] * 1000,
    pv_summary[m]["min_s"] * 1000, pv_summary[m]["max_s"] * 1000, pv_summary[m]["frames"],
    ", ".join("%.2f" % f for f in pv_summary[m]["first_frame_s"]),
    ", ".join("%.2f" % f for f in pv_summary[m]["lit_s"]) or "-") for m in MODES)
v = verdicts
with open(os.path.join(here, "results.md"), "w") as md:
    md.write("""# Rendering benchmark results (generated by run_benchmark.py)

Machine: %s, %d cores, %s; OpenGL: %s.
800x600, Colin27 brain (`ch2bet.nii.gz`, 181x217x181, 1 mm) with `T1Brain.json`, camera
orbiting; %d frames per mode and round (%d for the volumetric shadows), %d rounds, modes
interleaved. NeuroGlow: K = 32, R = 16 mm, the simulated motor activation (truth x 0.6) on
its EPI grid. Volumetric shadows: GlobalIlluminationReach 0.5, VolumetricScatteringBlending 1.
"stock" is VTK's GPU ray caster (`vtkOpenGLGPUVolumeRayCastMapper`), the mapper ParaView's
volume representation uses.

## A: `neuroglow render` (same ray caster class for both, 1 mm steps, no auto-adjustment)
| mode | median ms | per-round medians ms | first frame s (per round) |
|---|---|---|---|
%s

**NeuroGlow LAO + emission = %.2fx the stock mapper shaded** (target <= 1.2x: %s);
**%.1fx faster than its volumetric shadows** (target >= 5x: %s).

## B: ParaView (pvbatch), "NeuroGlow Volume" against the stock "Volume" representation
| mode | median ms | mean ms | range ms | frames | first frame s (per round) | lighting done s (per round) |
|---|---|---|---|---|---|---|
%s

**NeuroGlow LAO + emission = %.2fx ParaView shaded** (target <= 1.2x: %s);
**%.1fx faster than ParaView's volumetric shadows** (target >= 5x: %s).

The first NeuroGlow frame is drawn at once, without lighting; AL and AE are computed on the
representation's lighting thread meanwhile ("lighting done": from the start of the first
frame), and the timed frames draw them. Later rounds reuse the lighting.
""" % (machine["cpu"], machine["cores"], machine["system"], "; ".join(machine.get("opengl", [])), frames, shadow_frames,
       rounds, cli_rows, v["A"]["ratio_to_shaded"], v["A"]["ratio_verdict"], v["A"]["speedup_over_shadows"],
       v["A"]["speedup_verdict"], pv_rows, v["B"]["ratio_to_shaded"], v["B"]["ratio_verdict"],
       v["B"]["speedup_over_shadows"], v["B"]["speedup_verdict"]))
open(os.path.join(here, "printed.log"), "w").write("\n".join(log_lines) + "\n")
say("wrote %s" % os.path.join(here, "results.md"))
