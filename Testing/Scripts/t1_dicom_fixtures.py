"""Classic DICOM T1 series for tests, written with pydicom (independently of NeuroGlow's C++
reader), and dcm2niix's reading of them as the reference.

write_oblique_series(folder, values, spacing, turn, origin_ras, uid, ...) writes values[i, j, k]
(i along a row, j down a column, k along the slices) on a grid whose axes are the columns of
`turn` (RAS), voxel (0, 0, 0) at origin_ras (mm), one MR Image Storage file per slice under
shuffled names, slices numbered against the normal, int16 with RescaleSlope SLOPE and
RescaleIntercept INTERCEPT; returns the grid's voxel -> RAS affine. The patient, study and
series it names are its keyword arguments.
dcm2niix(path, out) is dcm2niix's NIfTI of a folder (or of a file: its folder alone);
corners(image) the world (RAS mm) corners of a NIfTI image's grid.
"""
import itertools
import os
import random
import shutil
import subprocess

import nibabel
import numpy as np
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, generate_uid

MR_IMAGE_STORAGE = "1.2.840.10008.5.1.4.1.1.4"
SLOPE, INTERCEPT = 0.5, -100.0


def rotation(ax_deg, ay_deg):
    a, b = np.radians(ax_deg), np.radians(ay_deg)
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    return ry @ rx


def slice_dataset(ids, number, position, orientation, spacing, thickness, pixels):
    """One classic MR Image Storage slice; position and orientation in DICOM's LPS mm."""
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = MR_IMAGE_STORAGE
    meta.MediaStorageSOPInstanceUID = generate_uid()
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds = FileDataset(None, {}, file_meta=meta, preamble=b"\0" * 128)
    ds.SOPClassUID, ds.SOPInstanceUID = MR_IMAGE_STORAGE, meta.MediaStorageSOPInstanceUID
    ds.Modality, ds.PatientName, ds.PatientID = "MR", ids["patient_name"], ids["patient_id"]
    ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = ids["study"], ids["series"], ids["frame"]
    ds.SeriesDescription, ds.SeriesNumber, ds.InstanceNumber = ids["description"], ids["series_number"], number
    ds.StudyDate, ds.SeriesTime, ds.AcquisitionTime = "20240101", "120000", "120000"
    ds.StudyTime, ds.StudyID, ds.AccessionNumber = "120000", "1", ""  # for a DICOMDIR's study record
    ds.ImageType = ["ORIGINAL", "PRIMARY", "M", "ND"]
    ds.ImagePositionPatient = ["%.6f" % x for x in position]
    ds.ImageOrientationPatient = ["%.8f" % x for x in orientation]
    ds.PixelSpacing = ["%.4f" % spacing[0], "%.4f" % spacing[1]]  # between rows, between columns
    ds.SliceThickness = "%.4f" % thickness
    ds.RescaleSlope, ds.RescaleIntercept, ds.RescaleType = SLOPE, INTERCEPT, "US"
    ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, "MONOCHROME2"
    ds.Rows, ds.Columns = pixels.shape
    ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 1
    ds.PixelData = pixels.astype("<i2").tobytes()
    ds.is_little_endian, ds.is_implicit_VR = True, False
    return ds


def write_oblique_series(folder, values, spacing, turn, origin_ras, uid, description="T1 MPRAGE oblique",
                         study=None, frame=None, patient_name="Test^T1", patient_id="NG0001", series_number=2,
                         extension=""):
    """values[i, j, k] on a grid turned by `turn` (RAS), one file per slice (named IMnnnnn +
    `extension`); returns the grid's voxel -> RAS affine."""
    os.makedirs(folder, exist_ok=True)
    ids = {"patient_name": patient_name, "patient_id": patient_id, "study": study or generate_uid(),
           "frame": frame or generate_uid(), "series": uid, "description": description,
           "series_number": series_number}
    lps = np.diag([-1.0, -1.0, 1.0])
    axes_ras = turn  # columns: RAS directions of i, j, k
    affine = np.eye(4)
    affine[:3, :3] = axes_ras @ np.diag(spacing)
    affine[:3, 3] = origin_ras
    row_lps, column_lps = lps @ axes_ras[:, 0], lps @ axes_ras[:, 1]
    names = ["IM%05d%s" % (n, extension) for n in random.Random(7).sample(range(10000, 99999), values.shape[2])]
    for k in range(values.shape[2]):
        position_lps = lps @ (affine[:3, :3] @ np.array([0, 0, k]) + affine[:3, 3])
        stored = np.round((values[:, :, k].T - INTERCEPT) / SLOPE)  # rows = j, columns = i
        ds = slice_dataset(ids, values.shape[2] - k, position_lps, list(row_lps) + list(column_lps),
                           (spacing[1], spacing[0]), spacing[2], stored)
        ds.save_as(os.path.join(folder, names[k]), write_like_original=False)
    return affine


def dcm2niix(path, out):
    """dcm2niix's NIfTI of the DICOM at `path` (a folder, or a file: its folder alone), in `out`."""
    os.makedirs(out)
    source = path
    if os.path.isfile(path):
        source = os.path.join(out, "in")
        os.makedirs(source)
        shutil.copy(path, source)
    subprocess.run(["dcm2niix", "-z", "n", "-b", "n", "-p", "n", "-f", "t1", "-o", out, source],
                   check=True, capture_output=True)
    files = sorted(f for f in os.listdir(out) if f.endswith(".nii"))
    return nibabel.load(os.path.join(out, files[0]))


def corners(image_affine, shape):
    """The world (RAS mm) positions of a grid's 8 outer voxel corners, sorted."""
    shape = np.array(shape[:3])
    points = [image_affine @ np.append(np.array(c) * shape - 0.5, 1.0) for c in itertools.product((0, 1), repeat=3)]
    return np.array(sorted(tuple(np.round(p[:3], 6)) for p in points))
