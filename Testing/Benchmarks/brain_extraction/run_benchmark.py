#!/usr/bin/env python3
"""Brain extraction benchmark (issue #20): wall time on this machine and Dice against the
truth for the Colin27 T1 with its scalp, three copies moved by known affines (about 10
degrees, 10 mm, 5-8% scale) with smooth intensity biases of 15-25%, and two copies warped
non-linearly (3 and 5 mm) that stand for another subject's anatomy. The same-run peer is the
registration alone: the template's mask carried back without the refinement on the T1.
Writes printed.log, results.json and results.md next to itself.
Usage: run_benchmark.py BUILD_DIR [DATA_DIR]
"""
import json
import os
import platform
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "..", "build")
data = sys.argv[2] if len(sys.argv) > 2 else os.environ.get("NEUROGLOW_DATA",
                                                            os.path.expanduser("~/.cache/neuroglow/data"))
program = os.path.join(build, "Logic", "Registration", "Testing", "NeuroGlowBrainExtractionBenchmark")


def machine():
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    return {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform(),
            "load_at_start": open("/proc/loadavg").read().split()[:3]}


def main():
    info = machine()
    run = subprocess.run([program, data], capture_output=True, text=True)
    printed = run.stdout
    open(os.path.join(here, "printed.log"), "w").write(printed + run.stderr)
    rows = [json.loads(line) for line in printed.splitlines() if line.startswith("{")]
    cases = [r for r in rows if "case" in r]
    summary = next(r["summary"] for r in rows if "summary" in r)
    settings = next(r for r in rows if "settings" in r)
    json.dump({"machine": info, "settings": settings, "cases": cases, "summary": summary},
              open(os.path.join(here, "results.json"), "w"), indent=2)
    lines = ["# Brain extraction: results", "",
             "Machine: %s, %d cores, %s; load at start %s." % (info["cpu"], info["cores"], info["system"],
                                                              " ".join(info["load_at_start"])),
             "Settings: %s." % json.dumps(settings["settings"]), "",
             "| case | Dice | Dice, registration alone | wall s | voxels | truth voxels | affine error mm |",
             "|---|---|---|---|---|---|---|"]
    for c in cases:
        lines.append("| %s | %.4f | %.4f | %.2f | %d | %d | %.2f |" % (
            c["case"], c["dice"], c["dice_registration_only"], c["seconds"], c["voxels"], c["truth_voxels"],
            c["affine_error_mm"]))
    lines += ["", "Worst Dice %.4f (target 0.9), slowest %.2f s." % (summary["worst_dice"], summary["slowest_s"]),
              "", "Printed:", "", "```", printed.strip(), "```", ""]
    open(os.path.join(here, "results.md"), "w").write("\n".join(lines))
    print("\n".join(lines))
    return run.returncode


if __name__ == "__main__":
    sys.exit(main())
