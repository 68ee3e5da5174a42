#!/usr/bin/env python3
"""Crash recovery: `neuroglow session --headless` killed with SIGKILL at three moments of a
replayed run (early, mid-run, late; the moment within each chosen at random, seed printed).
After each kill: every volume the log says was recorded reads back bit for bit (against the
simulated run, with nibabel) and replays with its SHA-256 checked (`neuroglow receive
--source replay:RECORDING`); session.jsonl parses line by line up to at most one torn last
line; no volume file is half-written under its final name (a torn write can only leave a
hidden .tmp- file). Then `neuroglow session --resume` continues each killed session on the
same replay: the recording ends up with every volume of the run exactly once, bit for bit,
its log whole (a torn last line cut off), the recorded volumes refilled the window, and the
activity map and motion estimates equal those of an uninterrupted session on the same run.
Usage: kill_test.py NEUROGLOW DATA_DIR"""
import json, os, random, signal, subprocess, sys, tempfile, time

import nibabel as nib
import numpy as np

ng, data = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="neuroglow-kill-")
volumes = 40
subprocess.run([ng, "simulate", "--t1", os.path.join(data, "ch2.nii.gz"), "--atlas", os.path.join(data, "aal.nii.gz"),
                "--labels", "Precentral_L", "--out", os.path.join(work, "sim"),
                "--volumes", str(volumes), "--quiet"], check=True)
run = np.asarray(nib.load(os.path.join(work, "sim", "run.nii.gz")).dataobj)
session = [ng, "session", "--headless", "--source", f"replay:{work}/sim/run.nii.gz?speed=8", "--t1",
           os.path.join(data, "ch2bet.nii.gz"), "--period", "40", "--no-illumination"]
subprocess.run(session + ["--out", os.path.join(work, "uninterrupted")], check=True, capture_output=True)
reference = np.asarray(nib.load(os.path.join(work, "uninterrupted", "activity.nii.gz")).dataobj)
reference_motion = np.loadtxt(os.path.join(work, "uninterrupted", "motion.par"))
seed = int(time.time()) % 100000
rng = random.Random(seed)
print(f"seed {seed}")
passed = failed = 0


def check(ok, text):
    global passed, failed
    print(("ok:   " if ok else "FAIL: ") + text)
    passed, failed = passed + ok, failed + (not ok)


for n, (low, high) in enumerate([(2, 6), (12, 20), (26, 34)]):
    target = rng.randint(low, high)
    out = os.path.join(work, f"s{n}")
    proc = subprocess.Popen(session + ["--out", out], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    recording = os.path.join(out, "recording")
    deadline = time.time() + 120
    while time.time() < deadline:
        done = [f for f in os.listdir(recording) if f.startswith("vol_")] if os.path.isdir(recording) else []
        if len(done) >= target:
            break
        time.sleep(0.01)
    time.sleep(rng.uniform(0.0, 0.25))  # anywhere in the next volume's write
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    lines = open(os.path.join(recording, "session.jsonl"), "rb").read().split(b"\n")
    parsed, torn = [], 0
    for i, raw in enumerate(lines):
        if not raw:
            continue
        try:
            parsed.append(json.loads(raw))
        except ValueError:
            torn += 1 if i >= len(lines) - 2 else 100  # only the last line may be torn
    logged = [p for p in parsed if p.get("event") == "volume"]
    check(torn <= 1, f"kill {n + 1} after {target}+ volumes: session.jsonl valid up to its last line "
                     f"({len(parsed)} lines, {torn} torn)")
    files = sorted(f for f in os.listdir(recording) if f.startswith("vol_"))
    intact = all(np.array_equal(np.asarray(nib.load(os.path.join(recording, p["file"])).dataobj),
                                run[..., p["index"]]) for p in logged)
    check(intact and len(logged) >= target and set(p["file"] for p in logged) <= set(files) and
          len(files) - len(logged) <= 1,
          f"kill {n + 1}: the {len(logged)} logged volumes read back bit for bit ({len(files)} files, "
          f"at most one written but not yet logged)")
    replay = subprocess.run([ng, "receive", "--source", f"replay:{recording}?speed=0", "--record",
                             os.path.join(work, f"replayed{n}")], capture_output=True, text=True)
    summary = json.loads(replay.stdout) if replay.returncode == 0 else {}
    check(summary.get("recorded") == len(logged),
          f"kill {n + 1}: the recording replays with every SHA-256 checked ({summary.get('recorded')} volumes)")

    # Resume: the same command's settings from the folder, the same replay from its start.
    resumed = subprocess.run([ng, "session", "--headless", "--resume", out], capture_output=True, text=True)
    summary = json.loads(resumed.stdout) if resumed.returncode == 0 else {}
    lines = [json.loads(raw) for raw in open(os.path.join(recording, "session.jsonl"), "rb").read().split(b"\n")
             if raw]  # raises (fails the test) if any line is broken
    logged_now = [p for p in lines if p.get("event") == "volume"]
    indices = [p["index"] for p in logged_now]
    files = sorted(f for f in os.listdir(recording) if f.startswith("vol_"))
    whole = (sorted(indices) == list(range(volumes)) and len(files) == volumes and
             all(np.array_equal(np.asarray(nib.load(os.path.join(recording, p["file"])).dataobj), run[..., p["index"]])
                 for p in logged_now))
    check(resumed.returncode == 0 and whole and any(p.get("event") == "resume" for p in lines),
          f"kill {n + 1}: --resume completes the recording: each of the {volumes} volumes once, bit for bit, "
          f"the log whole ({len(logged_now)} volume lines; rc {resumed.returncode} {resumed.stderr[-300:] if resumed.returncode else ''})")
    check(summary.get("refilled", 0) >= len(logged) and summary.get("processed") == volumes,
          f"kill {n + 1}: the {summary.get('refilled')} recorded volumes refilled the window, "
          f"{summary.get('processed')} processed in all")
    if resumed.returncode == 0:
        activity = np.asarray(nib.load(os.path.join(out, "activity.nii.gz")).dataobj)
        motion = np.loadtxt(os.path.join(out, "motion.par"))
        check(motion.shape == reference_motion.shape and np.abs(motion - reference_motion).max() < 1e-4 and
              np.abs(activity - reference).max() < 1e-4,
              f"kill {n + 1}: the resumed session's map and motion equal the uninterrupted session's "
              f"(largest difference {np.abs(activity - reference).max():.2g})")
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
