#!/usr/bin/python3
"""`neuroglow report` on a short replay session of a simulated motor run, checked with Python's
html.parser, numpy, scipy and nibabel only: every item of the report is there with the numbers
of the folder (settings = session_command.json, events = events.tsv, FD = fd.tsv, motion =
motion.par, QA = qa.json, latency percentiles = numpy's on timings.jsonl, clusters = an
independent Benjamini-Hochberg + scipy.ndimage.label of the final map, the largest two on the
simulated precentral activation with AAL's labels); the session wrote a report at its stop;
a real browser (chromium, headless) shows it with the mosaic's colours; the PDF tool's PDF has
its pages, text and pictures; markup in the folder comes out as text; a folder missing parts
(timings.jsonl; the 3D views without a display) gives a report saying so; a folder that is not a session is refused in one line.
Runs under Xvfb (the 3D views need OpenGL).
Usage: report_cli_test.py NEUROGLOW NEUROGLOW_REPORT_PDF DATA_DIR
"""
import base64
import csv
import html.parser
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile

import nibabel
import numpy as np
from PIL import Image
from scipy import ndimage

neuroglow, pdf_tool, data = sys.argv[1], sys.argv[2], sys.argv[3]
work = tempfile.mkdtemp(prefix="neuroglow-report-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


class Report(html.parser.HTMLParser):
    """Tables by id (rows of cell texts), SVG elements' attributes, images, all text, start tags."""

    def __init__(self, text):
        super().__init__()
        self.tables, self.svg, self.images, self.text, self.tags = {}, [], {}, [], []
        self.table, self.row, self.cell, self.svg_id = None, None, None, None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append(tag)
        if tag == "table":
            self.table = self.tables.setdefault(a.get("id", ""), [])
        elif tag == "tr" and self.table is not None:
            self.row = []
            self.table.append(self.row)
        elif tag in ("td", "th") and self.row is not None:
            self.cell = []
        elif tag == "svg":
            self.svg_id = a.get("id")
        elif self.svg_id:
            self.svg.append((self.svg_id, tag, a))
        if tag == "img":
            self.images[a.get("id")] = a.get("src", "")

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self.cell is not None:
            self.row.append("".join(self.cell).strip())
            self.cell = None
        elif tag == "table":
            self.table = self.row = None
        elif tag == "svg":
            self.svg_id = None

    def handle_data(self, d):
        self.text.append(d)
        if self.cell is not None:
            self.cell.append(d)

    def key_values(self, id):
        return {r[0]: r[1] for r in self.tables.get(id, []) if len(r) == 2}

    def series(self, plot, name):
        for svg_id, tag, a in self.svg:
            if svg_id == plot and tag == "polyline" and a.get("data-name") == name:
                return [float(v) for v in a["data-values"].split()]
        return None

    def marks(self, plot, kind):
        return [float(a["data-x"]) for svg_id, tag, a in self.svg if svg_id == plot and a.get("class") == kind]


def run(*args, **kw):
    return subprocess.run([neuroglow] + list(args), capture_output=True, text=True, **kw)


def close(a, b, rel=1e-5, abs_=1e-6):
    return len(a) == len(b) and np.allclose(np.asarray(a, float), np.asarray(b, float), rtol=rel, atol=abs_)


# A 60-volume motor run, replayed at 10x; volumes moving over 0.4 mm are censored. The
# session runs without the display, so its own report at the stop has no 3D views.
sim, out = os.path.join(work, "sim"), os.path.join(work, "session")
subprocess.run([neuroglow, "simulate", "--t1", "%s/ch2.nii.gz" % data, "--atlas", "%s/aal.nii.gz" % data,
                "--labels", "Precentral_L,Precentral_R", "--out", sim, "--volumes", "60", "--cnr", "3", "--quiet"],
               check=True)
session = run("session", "--headless", "--source", "replay:%s?speed=10" % os.path.join(sim, "run.nii.gz"),
              "--t1", "%s/ch2.nii.gz" % data, "--period", "40", "--censor-fd", "0.4", "--out", out,
              env={k: v for k, v in dict(os.environ, NEUROGLOW_BRAIN_TEMPLATE=data).items() if k != "DISPLAY"})
if session.returncode != 0:
    print(session.stderr)
    raise SystemExit("session failed")
at_stop = os.path.join(out, "report.html")
check("the session wrote its report at the stop", os.path.exists(at_stop) and "report in" in session.stderr)
stop_page = open(at_stop).read() if os.path.exists(at_stop) else ""
check("without the atlas installed, that report says the labels are absent",
      "No atlas labels: no AAL atlas in /usr/share/mricron/templates" in stop_page or
      os.path.exists("/usr/share/mricron/templates/aal.nii.gz"))
check("without a display (the session ran without one), it says the 3D views are absent and why",
      "3D views: no X display for OpenGL" in stop_page and 'id="view1"' not in stop_page and 'id="mosaic"' in stop_page)

written = os.path.join(work, "report.html")
made = run("report", out, "--atlas", data, "--out", written)
check("neuroglow report writes the report", made.returncode == 0 and json.loads(made.stdout)["report"] == written,
      made.stderr.strip())
page = open(written).read()
r = Report(page)
check("one self-contained file: no script, no external resource",
      "script" not in r.tags and "link" not in r.tags and all(s.startswith("data:image/png;base64,") for s in r.images.values()))
check("patient and series: a NIfTI T1 has no identity, and it says so",
      r.key_values("patient").get("Patient") == "T1 from NIfTI: no patient identity" and
      "64 x 64 x 22 voxels" in r.key_values("patient").get("fMRI series", ""))

settings = json.load(open(os.path.join(out, "session_command.json")))
shown = r.key_values("settings")
same = set(shown) == set(settings) and all(
    (shown[k] == v) if isinstance(v, str) else (json.loads(shown[k]) == v) for k, v in settings.items())
check("settings: every option of session_command.json with its value", same, "(%d options)" % len(settings))

events = list(csv.DictReader(open(os.path.join(out, "events.tsv")), delimiter="\t"))
rows = r.tables.get("events", [])[1:]
check("design: the events of events.tsv", [(float(e["onset"]), float(e["duration"]), e["trial_type"]) for e in events]
      == [(float(a), float(b), c) for a, b, c in rows] and r.key_values("design").get("Method") == "cca",
      "(%d events)" % len(rows))

fd = [float(x["fd_mm"]) for x in csv.DictReader(open(os.path.join(out, "fd.tsv")), delimiter="\t")]
check("FD plot: the values of fd.tsv", close(r.series("fd-plot", "FD"), fd), "(%d volumes)" % len(fd))
qa_rows = list(csv.DictReader(open(os.path.join(out, "qa.tsv")), delimiter="\t"))
censored = [i for i, q in enumerate(qa_rows) if q["censor_fd"] == "1"]
level = [float(a["data-at"]) for s, tag, a in r.svg if s == "fd-plot" and "data-at" in a]
check("FD plot: the censoring threshold and every censored volume marked",
      censored and r.marks("fd-plot", "censored") == censored and level == [0.4],
      "(%d censored)" % len(censored))
par = np.loadtxt(os.path.join(out, "motion.par"))
check("motion plots: translations in mm and rotations in degrees of motion.par",
      close(r.series("motion-plot", "tx"), par[:, 3]) and close(r.series("motion-plot", "tz"), par[:, 5]) and
      close(r.series("rotation-plot", "rx"), np.degrees(par[:, 0]), abs_=1e-5))
qa = json.load(open(os.path.join(out, "qa.json")))
table = r.key_values("qa")
check("QA: qa.json's summary (tSNR, FD, spikes, censored)", all(
    close([float(table[k])], [v], rel=1e-5) for k, v in qa.items()) and "tsnr_median_brain" in table and
    table.get("Censored volumes (left out of the maps)") == ", ".join(str(int(qa_rows[i]["acquisition"])) for i in censored))

# Latency: numpy's percentiles of timings.jsonl.
lines = [json.loads(l) for l in open(os.path.join(out, "timings.jsonl"))]
display = [1e3 * (l["displayed_s"] - l["arrival_s"]) for l in lines if "displayed_s" in l and not l.get("refill")]
processing = [1e3 * (l["processed_s"] - l["processing_started_s"]) for l in lines if not l.get("refill")]
latency = {row[0]: row[1:] for row in r.tables.get("latency", [])[1:]}
expected = lambda v: [len(v)] + [np.percentile(v, q) for q in (50, 90, 95, 99, 100)]
check("latency: count and median, p90, p95, p99, max as numpy computes them from timings.jsonl",
      close([float(x) for x in latency["arrival to display"]], expected(display), rel=1e-4) and
      close([float(x) for x in latency["processing"]], expected(processing), rel=1e-4),
      "(median display %.1f ms)" % np.median(display))

# Clusters: Benjamini-Hochberg over the map's voxels, positive only, face-connected components.
value = nibabel.load(os.path.join(out, "activity_whole_run.nii.gz"))
v, p = value.get_fdata(), nibabel.load(os.path.join(out, "pvalue_whole_run.nii.gz")).get_fdata()
mask = v != 0
ps = np.sort(p[mask])
passed = ps <= 0.05 * np.arange(1, ps.size + 1) / ps.size
threshold = ps[np.nonzero(passed)[0].max()] if passed.any() else 0.0
labels, n = ndimage.label(mask & (v > 0) & (p <= threshold))
sizes = sorted((np.bincount(labels.ravel())[1:]).tolist(), reverse=True)
clusters = r.tables.get("clusters", [])[1:]
more = int(page.split('id="more-clusters">')[1].split()[0]) if 'id="more-clusters"' in page else 0
check("clusters: the sizes an independent FDR and labelling find",
      [int(c[1]) for c in clusters] == sizes[:len(clusters)] and len(clusters) + more == n and
      abs(float(clusters[0][2]) - sizes[0] * 3.75 ** 3) < 0.01 * sizes[0] * 3.75 ** 3, "(%d clusters)" % n)
truth = nibabel.load(os.path.join(sim, "truth", "activation.nii.gz")).get_fdata() > 0
inverse = np.linalg.inv(value.affine)
def on_truth(ras):
    ijk = np.rint(inverse @ np.append(ras, 1.0))[:3].astype(int)
    near = truth[max(ijk[0] - 1, 0):ijk[0] + 2, max(ijk[1] - 1, 0):ijk[1] + 2, max(ijk[2] - 1, 0):ijk[2] + 2]
    return near.any()
top = [[float(x) for x in c[5].split(",")] for c in clusters[:2]]
labels_top = [c[7] for c in clusters[:2]]
check("the two largest clusters peak on the simulated precentral activation, labelled by AAL on their side",
      all(on_truth(t) for t in top) and top[0][0] * top[1][0] < 0 and
      labels_top == ["Precentral_L" if t[0] < 0 else "Precentral_R" for t in top],
      "(peaks %s, %s)" % (top, labels_top))
fmri_to_t1 = np.loadtxt(os.path.join(out, "fmri_to_t1.txt"))
check("peaks in T1 RAS are the fMRI peaks through fmri_to_t1.txt", all(
    np.abs(fmri_to_t1 @ np.append(t, 1.0) - np.append([float(x) for x in c[6].split(",")], 1.0)).max() < 0.11
    for t, c in zip(top, clusters[:2])))

version = run("--version").stdout.strip().split()[-1]
check("software version and the not-for-diagnosis line", ("NeuroGlow " + version) in page and
      "Not for diagnosis alone" in page)
pictures = {k: Image.open(io.BytesIO(base64.b64decode(s.split(",", 1)[1]))).convert("RGB") for k, s in r.images.items()}
def hot(image):  # the glow's and the mosaic's red to yellow
    a = np.asarray(image).astype(int)
    return int(((a[..., 0] > 200) & (a[..., 2] < 100) & (a[..., 0] - a[..., 2] > 120)).sum())
check("the mosaic and two 3D views, the activation coloured in each",
      set(pictures) == {"mosaic", "view1", "view2"} and all(hot(im) > 50 for im in pictures.values()),
      "(hot pixels %s)" % {k: hot(im) for k, im in pictures.items()})

# A real browser: chromium, headless, a full-page screenshot that is not blank.
shot = os.path.join(work, "screenshot.png")
subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                "--window-size=1000,5200", "--screenshot=" + shot, "file://" + written],
               capture_output=True, timeout=60)
ok = os.path.exists(shot)
screen = Image.open(shot).convert("RGB") if ok else None
check("the report opens in chromium: the screenshot shows text, the mosaic and its colours",
      ok and np.asarray(screen).std() > 20 and hot(screen) > 200, "(hot pixels %d)" % (hot(screen) if ok else 0))
os.makedirs(os.environ.get("NEUROGLOW_SCREENSHOTS", work), exist_ok=True)
if ok and os.environ.get("NEUROGLOW_SCREENSHOTS"):
    shutil.copy(shot, os.path.join(os.environ["NEUROGLOW_SCREENSHOTS"], "report.png"))

# The PDF through Qt.
pdf = os.path.join(work, "report.pdf")
made = subprocess.run([pdf_tool, written, pdf], capture_output=True, text=True)
info = subprocess.run(["pdfinfo", pdf], capture_output=True, text=True).stdout if made.returncode == 0 else ""
pages = int(info.split("Pages:")[1].split()[0]) if "Pages:" in info else 0
text = subprocess.run(["pdftotext", "-layout", pdf, "-"], capture_output=True, text=True).stdout if pages else ""
pdf_images = subprocess.run(["pdfimages", "-list", pdf], capture_output=True, text=True).stdout.splitlines()[2:]
check("the PDF is a PDF of several pages", open(pdf, "rb").read(5) == b"%PDF-" and pages >= 3 and
      json.loads(made.stdout)["pages"] == pages, "(%d pages)" % pages)
check("the PDF holds the report's items: headings, patient line, clusters' labels, latency, settings",
      all(s in text for s in ["Patient and series", "T1 from NIfTI: no patient identity", "Settings (session_command.json)",
                              "Quality", "Activated clusters", "Precentral_L", "Latency", "arrival to display",
                              "Not for diagnosis alone", "NeuroGlow " + version, "censor_fd_mm"]))
check("the PDF holds the pictures and the charts (motion x2, FD, latency: drawn from the SVG)",
      len(pdf_images) == 3 + 4, "(%d images)" % len(pdf_images))

# Markup in the folder is text; a folder missing parts says so; not a session folder: one line.
hostile = os.path.join(work, "hostile")
shutil.copytree(out, hostile, ignore=shutil.ignore_patterns("recording"))
settings["source"] = "replay:<script>alert('x')</script>"
json.dump(settings, open(os.path.join(hostile, "session_command.json"), "w"))
os.remove(os.path.join(hostile, "timings.jsonl"))
made = run("report", hostile, "--no-views", "--atlas", data)
h = Report(open(os.path.join(hostile, "report.html")).read())
check("markup from the folder comes out as text", made.returncode == 0 and "script" not in h.tags and
      "replay:<script>alert('x')</script>" in h.key_values("settings").get("source", ""))
check("a missing timings.jsonl: a report that says so, not a failure",
      "No latency statistics" in "".join(h.text) and "timings.jsonl: " in "".join(h.text) and
      "not in the report: timings.jsonl" in made.stderr)
refused = run("report", sim)
check("a folder that is not a session folder is refused in one line, exit 2", refused.returncode == 2 and
      refused.stderr.count("\n") == 1 and "is not a session folder" in refused.stderr, refused.stderr.strip())

shutil.rmtree(work)
print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
