"""pvpython test of client-server mode (issue #23): connected to a pvserver on loopback (one
process, or two under MPI), the plugin loads on both sides, a NeuroGlowSession replays a
simulated motor run on the server, the client reads its status through the proxy alone and
counts every volume, the panel's information properties answer (snapshot version, running,
cue), the mosaic arrives on the client, the recording is on the server's disk, and the
NeuroGlow Volume drawn by the server glows over both precentral gyri in the delivered image.
With two server processes the representation says that the first draws the whole T1.
Usage: pvpython client_server_test.py PLUGIN NEUROGLOW DATA_DIR SOURCE_DIR OUT_DIR PORT PROCESSES
"""
import os
import subprocess
import sys
import tempfile
import time

import nibabel
import numpy
from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util.numpy_support import vtk_to_numpy

plugin, neuroglow, data, source, out = sys.argv[1:6]
port, processes = int(sys.argv[6]), int(sys.argv[7])
sys.path.insert(0, os.path.join(source, "Testing", "Scripts"))
from neuroglow_fixtures import apply_neuroglow_presets, black_background  # noqa: E402
os.makedirs(out, exist_ok=True)
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail), flush=True)


def status_of(session):
    session.UpdatePipeline()
    table = servermanager.Fetch(session, 0, idx=2)  # the first server process's: the session's
    row = {table.GetColumn(c).GetName(): table.GetColumn(c).GetValue(0) for c in range(table.GetNumberOfColumns())}
    return row, table


def information(proxy, name):
    proxy.SMProxy.UpdatePropertyInformation(proxy.SMProxy.GetProperty(name))
    return proxy.GetPropertyValue(name)


def picture(view, name):
    Render(view)
    path = os.path.join(out, name)
    SaveScreenshot(path, view, ImageResolution=[400, 400])
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    return vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3].astype(float) / 255.0


connection = Connect("localhost", port)
check("connected to the pvserver on loopback with %d process(es)" % processes,
      connection is not None and connection.GetNumberOfDataPartitions() == processes,
      "(%s partitions)" % (connection.GetNumberOfDataPartitions() if connection else "no"))
LoadPlugin(plugin, remote=False, ns=globals())
LoadPlugin(plugin, remote=True, ns=globals())

work = tempfile.mkdtemp(prefix="neuroglow-client-server-")
sim = os.path.join(work, "sim")
volumes = 60
subprocess.run([neuroglow, "simulate", "--t1", os.path.join(data, "ch2.nii.gz"), "--atlas",
                os.path.join(data, "aal.nii.gz"), "--labels", "Precentral_L,Precentral_R", "--out", sim,
                "--volumes", str(volumes), "--cnr", "3", "--motion-mm", "0.5", "--motion-deg", "0.5", "--quiet"],
               check=True)
folder = os.path.join(work, "session")
# The T1 without its scalp (Colin27's brain): no brain extraction needed to see the glow.
t1_path = os.path.join(data, "ch2bet.nii.gz")
session = NeuroGlowSession(Source="replay:%s?speed=10" % os.path.join(sim, "run.nii.gz"), T1FileName=t1_path,
                           OutputFolder=folder, Period=40, Window=80, BrainExtraction=0)
session.Running = 1
check("the session runs on the server", information(session, "RunningInfo") == 1,
      "(last error: %r)" % information(session, "LastError"))
versions, counts, cues = [], [], set()
drained, row = False, {}
deadline = time.time() + 300
while time.time() < deadline and not drained:
    versions.append(information(session, "SnapshotVersion"))
    cues.add(information(session, "Cue"))
    row, table = status_of(session)
    counts.append(row.get("processed", 0))
    drained = row.get("drained") == 1
    time.sleep(0.25)
check("the status read on the client counts every volume", drained and counts[-1] == volumes and
      row.get("recorded") == volumes, "(processed %s, recorded %s)" % (counts[-1] if counts else None, row.get("recorded")))
check("the counts only go up", all(b >= a for a, b in zip(counts, counts[1:])))
check("the snapshot version tells the client when to fetch", versions == sorted(versions) and
      versions[-1] > versions[0], "(%s .. %s)" % (versions[0], versions[-1]))
check("the subject's cue is read from the server's acquisition clock", {1, 2} <= cues, "(%s)" % sorted(cues))
where = row.get("session_folder", "")
check("the status names the session folder with the server's host", where.endswith(":" + folder), "(%s)" % where)
log = table.GetFieldData().GetAbstractArray("log")
check("the panel's log arrives with the status", log is not None and log.GetNumberOfValues() > 0)
matrix_array = table.GetFieldData().GetArray("fmri_to_t1")
matrix = [matrix_array.GetValue(n) for n in range(16)] if matrix_array else None
check("and the fMRI->T1 matrix", matrix is not None and abs(matrix[15] - 1.0) < 1e-9)
motion = servermanager.Fetch(session, 0, idx=1)
check("the motion table has a row per volume", motion.GetNumberOfRows() == volumes, "(%d)" % motion.GetNumberOfRows())
mosaic = servermanager.Fetch(session, 0, idx=4)
dims = mosaic.GetDimensions()
check("the slice mosaic arrives on the client", dims[0] > 100 and dims[1] > 100 and
      mosaic.GetPointData().GetScalars().GetNumberOfComponents() == 3, "(%s)" % (dims,))
recorded = [f for f in os.listdir(os.path.join(folder, "recording")) if f.startswith("vol_")]
check("every volume is recorded on the server's disk", len(recorded) == volumes, "(%d)" % len(recorded))

t1 = NeuroGlowReader(FileNames=[t1_path])
view = CreateRenderView()
view.ViewSize = [400, 400]
view.OrientationAxesVisibility = 0
view.RemoteRenderThreshold = 1000.0  # even so, the NeuroGlow Volume asks for the server to draw
black_background(view)
rep = Show(t1, view)
rep.SetRepresentationType("NeuroGlow Volume")
ColorBy(rep, ("POINTS", "intensity"))
emission = apply_neuroglow_presets(os.path.join(source, "Resources", "Presets"))
rep.ScalarOpacityUnitDistance = 1.0
rep.Shade = 1
rep.Diffuse = 0.5
rep.Specular = 0.1
rep.SetScalarBarVisibility(view, False)
view.CameraParallelProjection = 1
view.ResetCamera()
camera = view.GetActiveCamera()
camera.SetFocalPoint(0.0, -18.0, 18.0)
camera.SetPosition(0.0, -18.0, 600.0)  # from above, anterior up
camera.SetViewUp(0.0, 1.0, 0.0)
camera.SetParallelScale(110.0)
rep.SMProxy.InvokeCommand("WaitForLighting")
plain = picture(view, "client_server_anatomy_%d.png" % processes)
rep.Activity = OutputPort(session, 0)
rep.FmriToT1Matrix = matrix
rep.EmissionLookupTable = emission
glowing = picture(view, "client_server_glow_%d.png" % processes)
check("the server draws the T1", plain.mean() > 0.05, "(mean %.3f)" % plain.mean())

truth = nibabel.load(os.path.join(sim, "truth", "activation.nii.gz"))
voxels = numpy.argwhere(truth.get_fdata() > 0.3)
world = nibabel.affines.apply_affine(numpy.array(matrix).reshape(4, 4) @ truth.affine, voxels)
renderer = view.GetRenderer()  # the client's, with the camera it sends to the server


def pixel_of(point):
    renderer.SetWorldPoint(point[0], point[1], point[2], 1.0)
    renderer.WorldToDisplay()
    x, y, _ = renderer.GetDisplayPoint()
    return int(round(x)), int(round(y))


difference = (glowing - plain).sum(axis=2)
for side, mask in (("left", world[:, 0] < 0), ("right", world[:, 0] > 0)):
    x, y = pixel_of(world[mask].mean(axis=0))
    block = difference[y - 2:y + 3, x - 2:x + 3].mean()
    check("the glow sits over the %s precentral gyrus" % side, block > 0.3, "(brighter by %.2f at %d,%d)" % (block, x, y))
x, y = pixel_of((0.0, -90.0, 20.0))  # occipital pole
check("the occipital lobe does not glow", abs(difference[y - 2:y + 3, x - 2:x + 3]).mean() < 0.05)
if processes > 1:
    # A T1 that ParaView splits across the processes (a VTK XML image, read in pieces) cannot be
    # lit: its AL and AE need each voxel's whole neighbourhood. It must not be drawn wrong at
    # the seams: nothing is drawn, and the server says why in one line.
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    image = nibabel.load(t1_path)
    voxels_t1 = numpy.asarray(image.dataobj, dtype=numpy.float32)
    split_image = vtkImageData()
    split_image.SetDimensions(*voxels_t1.shape)
    split_image.SetSpacing(*[float(v) for v in image.header.get_zooms()[:3]])
    split_image.SetOrigin(*[float(v) for v in image.affine[:3, 3]])
    scalars = numpy_to_vtk(voxels_t1.ravel(order="F"), deep=True)
    scalars.SetName("intensity")
    split_image.GetPointData().SetScalars(scalars)
    writer = vtkXMLImageDataWriter()
    writer.SetFileName(os.path.join(work, "t1.vti"))
    writer.SetInputData(split_image)
    writer.Write()
    pieces = XMLImageDataReader(FileName=[os.path.join(work, "t1.vti")])
    pieces.UpdatePipeline()
    Hide(t1, view)
    split_rep = Show(pieces, view)
    split_rep.SetRepresentationType("NeuroGlow Volume")
    ColorBy(split_rep, ("POINTS", "intensity"))
    split = picture(view, "client_server_split_%d.png" % processes)
    server_log = open(os.environ["NEUROGLOW_SERVER_LOG"], errors="replace").read()
    check("a T1 split across the server's processes is not drawn", split.mean() < 0.01, "(mean %.4f)" % split.mean())
    check("and the server says why in one line", "not drawn: the T1 arrives split across the server's 2 processes"
          in server_log)
session.Running = 0
row, _ = status_of(session)
check("stopped on the server, its exports written there", row.get("phase") == "stopped" and
      os.path.exists(os.path.join(folder, "activity.nii.gz")) and os.path.exists(os.path.join(folder, "report.html")),
      "(%s)" % row.get("phase"))

failed = results.count(False)
print("%d passed, %d failed" % (len(results) - failed, failed))
Delete(view)
del view, renderer
sys.exit(1 if failed else 0)
