#!/usr/bin/env python3
"""Soak: N volumes (default 1000) of a simulated motor run through `neuroglow session
--headless`, AE on, replayed at SPEED x the TR (default 4: a volume every 0.5 s, about what
the pipeline with a map and its AE per volume sustains here, so that the map path runs for
nearly every volume; at speed 0 the replay records the whole run within seconds, the queue
keeps 8 volumes in memory and the rest as their recorded files, and the worker, catching up,
maps only the last volume), resident memory sampled every 0.5 s from
/proc. Checks that no volume is lost (recorded and processed = N), that resident memory after
warm-up (once the first fifth of the run is processed) grows by at most 5%, and that processing time per volume
stays stable (median of the last tenth within 25% of the second tenth's). Writes
OUT/soak.json with the figures. Usage: soak.py NEUROGLOW DATA_DIR OUT_DIR [VOLUMES [SPEED]]"""
import json, os, platform, statistics, subprocess, sys, tempfile, time

ng, data, out = sys.argv[1], sys.argv[2], sys.argv[3]
volumes = int(sys.argv[4]) if len(sys.argv) > 4 else 1000
speed = sys.argv[5] if len(sys.argv) > 5 else "4"
os.makedirs(out, exist_ok=True)
work = tempfile.mkdtemp(prefix="neuroglow-soak-")
subprocess.run([ng, "simulate", "--t1", os.path.join(data, "ch2.nii.gz"), "--atlas", os.path.join(data, "aal.nii.gz"),
                "--labels", "Precentral_L,Precentral_R", "--out", os.path.join(work, "sim"), "--volumes",
                str(volumes), "--cnr", "2", "--quiet"], check=True)
session = os.path.join(work, "session")
started = time.time()
proc = subprocess.Popen([ng, "session", "--headless", "--source", f"replay:{work}/sim/run.nii.gz?speed={speed}",
                         "--t1", os.path.join(data, "ch2bet.nii.gz"), "--period", "40", "--out", session],
                        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
samples = []  # (seconds, recorded volumes, processed volumes, RSS kB)
while proc.poll() is None:
    try:
        rss = next(int(l.split()[1]) for l in open(f"/proc/{proc.pid}/status") if l.startswith("VmRSS:"))
        recorded = sum(1 for f in os.listdir(os.path.join(session, "recording")) if f.startswith("vol_"))
        processed = sum(1 for _ in open(os.path.join(session, "timings.jsonl")))
        samples.append((time.time() - started, recorded, processed, rss))
    except (OSError, StopIteration):
        pass
    time.sleep(0.5)
summary = json.loads(proc.stdout.read())
timings = [json.loads(l) for l in open(os.path.join(session, "timings.jsonl"))]
processing = [1e3 * (t["processed_s"] - t["processing_started_s"]) for t in timings if "processed_s" in t]
tenth = max(1, len(processing) // 10)
warm = [s for s in samples if s[2] >= volumes // 5]  # after the first fifth is processed
rss_warm, rss_end = (warm[0][3], max(s[3] for s in warm)) if warm else (0, 0)
rss_all_peak = max(s[3] for s in samples) if samples else 0
growth = (rss_end - rss_warm) / rss_warm if rss_warm else float("inf")
early, late = statistics.median(processing[tenth:2 * tenth]), statistics.median(processing[-tenth:])
figures = {"volumes": volumes, "replay_speed": speed, "received": summary["received"], "recorded": summary["recorded"],
           "processed": summary["processed"], "skipped": summary["skipped"], "maps": summary["maps"],
           "wall_s": round(time.time() - started, 1), "rss_after_warmup_mb": round(rss_warm / 1024, 1),
           "rss_peak_after_warmup_mb": round(rss_end / 1024, 1), "rss_growth_percent": round(100 * growth, 2),
           "rss_peak_whole_run_mb": round(rss_all_peak / 1024, 1),
           "processing_ms_median_second_tenth": round(early, 1), "processing_ms_median_last_tenth": round(late, 1),
           "machine": f"{platform.node()} {platform.machine()} {os.cpu_count()} cores",
           "rss_samples_s_recorded_processed_kb": [(round(t, 1), r, p, k) for t, r, p, k in samples[::4]]}
json.dump(figures, open(os.path.join(out, "soak.json"), "w"), indent=1)
passed = failed = 0
for ok, text in [
        (summary["recorded"] == volumes and summary["processed"] + summary["skipped"] == volumes and summary["skipped"] == 0,
         f"no volume lost: {summary['recorded']} recorded, {summary['processed']} processed of {volumes}"),
        (growth <= 0.05, f"resident memory after warm-up {rss_warm / 1024:.0f} MB -> peak {rss_end / 1024:.0f} MB "
                         f"({100 * growth:+.1f}%, at most +5%)"),
        (late <= 1.25 * early, f"processing stable: median {early:.0f} ms (second tenth) vs {late:.0f} ms (last tenth)")]:
    print(("ok:   " if ok else "FAIL: ") + text)
    passed, failed = passed + ok, failed + (not ok)
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
