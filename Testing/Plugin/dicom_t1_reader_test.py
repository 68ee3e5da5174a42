"""pvbatch test: NeuroGlowReader reads a DICOM T1 (an oblique classic series written here with
pydicom: a crop of Colin27 on a grid turned 30 degrees about x and 25 about y, anisotropic
voxels) at dcm2niix's world position:
- opened as one extensionless file of the series, as a .dcm file of a copy, as several files of
  it (what the file dialog hands over for a numbered group), and as a DICOMDIR (pydicom's
  FileSet: the files in subfolders): bounds, origin, spacing and direction equal dcm2niix's
  within 0.01 mm, and every voxel equals dcm2niix's voxel at the same world point;
- the patient and series (PatientName, PatientID, SeriesDescription, SeriesNumber) in the
  output's field data and in the reader's information properties; none for NIfTI;
- ParaView's reader factory offers NeuroGlowReader for the extensionless file, the .dcm file
  and the DICOMDIR, and not for a text file.
Usage: pvbatch dicom_t1_reader_test.py PLUGIN DATA_DIR
"""
import os
import shutil
import sys
import tempfile

import nibabel
import numpy as np
from pydicom.fileset import FileSet
from pydicom.uid import generate_uid
from vtk.util.numpy_support import vtk_to_numpy

from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "Scripts"))
import t1_dicom_fixtures  # noqa: E402

plugin, data = sys.argv[1:3]
LoadPlugin(plugin, remote=False, ns=globals())
work = tempfile.mkdtemp(prefix="neuroglow-dicom-reader-")
results = []


def check(what, ok, detail=""):
    results.append(bool(ok))
    print("%s: %s %s" % ("ok  " if ok else "FAIL", what, detail))


def read(names):
    """The reader, its output (vtkImageData) and that output's voxel -> RAS affine."""
    reader = NeuroGlowReader(FileNames=names)
    reader.UpdatePipeline()
    image = servermanager.Fetch(reader)
    affine = np.eye(4)
    if image is None or image.GetNumberOfPoints() == 0:
        return reader, None, affine
    direction = np.array([image.GetDirectionMatrix().GetElement(r, c) for r in range(3) for c in range(3)])
    affine[:3, :3] = direction.reshape(3, 3) @ np.diag(image.GetSpacing())
    affine[:3, 3] = image.GetOrigin()
    return reader, image, affine


def voxels(image):
    nx, ny, nz = image.GetDimensions()
    flat = vtk_to_numpy(image.GetPointData().GetArray("intensity")).astype(np.float64)
    return flat.reshape(nz, ny, nx).transpose(2, 1, 0)  # i fastest in VTK


def centre_bounds(affine, shape):
    """World (RAS mm) bounds of the grid's voxel centres: (xmin, xmax, ymin, ymax, zmin, zmax)."""
    corners = np.array([affine @ np.array([i, j, k, 1.0])
                        for i in (0, shape[0] - 1) for j in (0, shape[1] - 1) for k in (0, shape[2] - 1)])
    return [f(corners[:, d]) for d in range(3) for f in (np.min, np.max)]


def compare_with_dcm2niix(what, names, theirs):
    reader, image, ours = read(names)
    if image is None:
        check("%s: read" % what, False)
        return reader, None
    shape = image.GetDimensions()
    apart = np.abs(t1_dicom_fixtures.corners(ours, shape) - t1_dicom_fixtures.corners(theirs.affine, theirs.shape))
    check("%s: the grid's world corners equal dcm2niix's within 0.01 mm" % what, apart.max() < 0.01,
          "(%.2g mm apart)" % apart.max())
    bounds = reader.GetDataInformation().GetBounds()
    expected = centre_bounds(theirs.affine, theirs.shape)
    off = max(abs(a - b) for a, b in zip(bounds, expected))
    check("%s: ParaView's bounds equal dcm2niix's within 0.01 mm" % what, off < 0.01, "(%.2g mm)" % off)
    made = np.abs(ours - affine_made).max()
    check("%s: origin, spacing and direction are the grid made here" % what, made < 1e-3, "(%.2g)" % made)
    a, b = voxels(image), np.asarray(theirs.get_fdata(dtype=np.float64)).reshape(theirs.shape[:3])
    ijk = np.indices(a.shape).reshape(3, -1)
    theirs_ijk = (np.linalg.inv(theirs.affine) @ ours @ np.vstack([ijk, np.ones(ijk.shape[1])]))[:3]
    rounded = np.round(theirs_ijk).astype(int)
    inside = all(((rounded[d] >= 0) & (rounded[d] < b.shape[d])).all() for d in range(3))
    off_voxel = np.abs(theirs_ijk - rounded).max()
    same = inside and off_voxel < 0.01 and np.array_equal(a.reshape(-1), b[rounded[0], rounded[1], rounded[2]])
    check("%s: voxel for voxel equal to dcm2niix's (world to world)" % what, same,
          "(off by %.2g voxel)" % off_voxel)
    return reader, image


def field_text(image, name):
    array = image.GetFieldData().GetAbstractArray(name)
    return None if array is None else str(array.GetVariantValue(0).ToString())


def check_identity(what, reader, image):
    reader.UpdatePipelineInformation()
    shown = tuple(reader.GetPropertyValue(n) for n in ("PatientName", "PatientID", "SeriesDescription", "SeriesNumber"))
    check("%s: the reader's information properties name the patient and series" % what,
          shown == ("Doe^Jane", "NG0042", "T1 MPRAGE oblique", 3), str(shown))
    fields = tuple(field_text(image, n) for n in ("PatientName", "PatientID", "SeriesDescription"))
    number = image.GetFieldData().GetArray("SeriesNumber")
    check("%s: the output's field data names the patient and series" % what,
          fields == ("Doe^Jane", "NG0042", "T1 MPRAGE oblique") and number is not None and
          number.GetValue(0) == 3, str(fields))


# The series, as made here.
colin = nibabel.load(os.path.join(data, "ch2.nii.gz"))
crop = np.asarray(colin.dataobj, dtype=np.float64)[50:122, 60:150, 40:88]  # 72 x 90 x 48 voxels
values = np.round(crop * 3.0) * t1_dicom_fixtures.SLOPE + t1_dicom_fixtures.INTERCEPT
spacing, turn, origin = np.array([0.9, 1.1, 1.3]), t1_dicom_fixtures.rotation(30.0, 25.0), np.array([-40.0, -55.0, 10.0])
series = os.path.join(work, "series")
affine_made = t1_dicom_fixtures.write_oblique_series(series, values, spacing, turn, origin, generate_uid(),
                                                     patient_name="Doe^Jane", patient_id="NG0042", series_number=3)
with open(os.path.join(series, "README.txt"), "w") as text:
    text.write("exported by the scanner, not DICOM\n")
theirs = t1_dicom_fixtures.dcm2niix(series, os.path.join(work, "dcm2niix"))
files = sorted(os.path.join(series, f) for f in os.listdir(series) if f.startswith("IM"))

reader, image = compare_with_dcm2niix("one extensionless file of the series", [files[7]], theirs)
if image is not None:
    check_identity("one extensionless file", reader, image)
compare_with_dcm2niix("several files of the series", files[:5], theirs)

with_extension = os.path.join(work, "dcm")
os.makedirs(with_extension)
for f in files:
    shutil.copy(f, os.path.join(with_extension, os.path.basename(f) + ".dcm"))
dcm = sorted(os.path.join(with_extension, f) for f in os.listdir(with_extension))
compare_with_dcm2niix("a .dcm file of the series", [dcm[0]], theirs)

# A DICOMDIR (pydicom's File-set: its files in subfolders PT*/ST*/SE*).
medium = os.path.join(work, "medium")
file_set = FileSet()
for f in files:
    file_set.add(f)
file_set.write(medium)
dicomdir = os.path.join(medium, "DICOMDIR")
reader, image = compare_with_dcm2niix("its DICOMDIR", [dicomdir], theirs)
if image is not None:
    check_identity("its DICOMDIR", reader, image)

# NIfTI: no identity.
nifti = NeuroGlowReader(FileNames=[os.path.join(data, "ch2.nii.gz")])
nifti.UpdatePipeline()
nifti.UpdatePipelineInformation()
check("a NIfTI T1 has no patient or series",
      tuple(nifti.GetPropertyValue(n) for n in ("PatientName", "PatientID", "SeriesNumber")) == ("", "", -1)
      and servermanager.Fetch(nifti).GetFieldData().GetAbstractArray("PatientID") is None)

# ParaView's file dialog and OpenDataFile find the reader through its factory hints.
factory = servermanager.vtkSMProxyManager.GetProxyManager().GetReaderFactory()
session = servermanager.ActiveConnection.Session
for what, path, offered in (("an extensionless DICOM file", files[0], True), ("a .dcm file", dcm[0], True),
                            ("a DICOMDIR", dicomdir, True), ("a text file", os.path.join(series, "README.txt"), False)):
    readers = factory.GetReaders(path, session)
    names = [readers.GetString(n) for n in range(readers.GetNumberOfStrings())]
    check("the reader factory %s NeuroGlowReader for %s" % ("offers" if offered else "does not offer", what),
          ("NeuroGlowReader" in names) == offered, str(names[1::3]))

shutil.rmtree(work, ignore_errors=True)
print("%d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
