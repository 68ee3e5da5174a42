"""A classic T1 series written with pydicom (an independent writer), for the DICOM export's
test and benchmark: one MR Image Storage file per slice, int16, in DICOM's LPS mm."""
import os

import numpy as np
from pydicom.dataset import FileDataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, generate_uid

MR_IMAGE_STORAGE = "1.2.840.10008.5.1.4.1.1.4"


def write_t1_series(folder, values, affine, study, frame, series):
    """values[i, j, k] on `affine` (voxel -> RAS), one classic MR file per k slice (LPS)."""
    os.makedirs(folder)
    lps = np.diag([-1.0, -1.0, 1.0])
    axes = affine[:3, :3] / np.linalg.norm(affine[:3, :3], axis=0)
    spacing = np.linalg.norm(affine[:3, :3], axis=0)
    for k in range(values.shape[2]):
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID, meta.MediaStorageSOPInstanceUID = MR_IMAGE_STORAGE, generate_uid()
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        ds = FileDataset(None, {}, file_meta=meta, preamble=b"\0" * 128)
        ds.SOPClassUID, ds.SOPInstanceUID = MR_IMAGE_STORAGE, meta.MediaStorageSOPInstanceUID
        ds.Modality, ds.PatientName, ds.PatientID, ds.PatientSex = "MR", "Glow^Test", "NG-T1-7", "F"
        ds.StudyInstanceUID, ds.SeriesInstanceUID, ds.FrameOfReferenceUID = study, series, frame
        ds.StudyDate, ds.StudyTime, ds.AccessionNumber, ds.StudyID = "20240101", "120000", "ACC42", "S1"
        ds.SeriesDescription, ds.SeriesNumber, ds.InstanceNumber = "T1 MPRAGE", 3, k + 1
        ds.ImageType = ["ORIGINAL", "PRIMARY", "M", "ND"]
        ds.ImagePositionPatient = ["%.6f" % x for x in lps @ (affine @ [0, 0, k, 1])[:3]]
        ds.ImageOrientationPatient = ["%.8f" % x for x in list(lps @ axes[:, 0]) + list(lps @ axes[:, 1])]
        ds.PixelSpacing = ["%.4f" % spacing[1], "%.4f" % spacing[0]]
        ds.SliceThickness = "%.4f" % spacing[2]
        ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, "MONOCHROME2"
        ds.Rows, ds.Columns = values.shape[1], values.shape[0]
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 1
        ds.PixelData = np.round(values[:, :, k].T).astype("<i2").tobytes()
        ds.is_little_endian, ds.is_implicit_VR = True, False
        ds.save_as(os.path.join(folder, "T1_%03d.dcm" % k), write_like_original=False)
