"""Siemens mosaic DICOM files for intake tests and benchmarks, written with pydicom from the
real heudiconv mosaic (axasc35.dcm, 64x64x35), independently of NeuroGlow's C++ reader.

make_mosaic(template, volume, acquisition, path, series_uid=None) writes `volume` (a uint16
array of 64x64xN voxels, i along rows of the image) as one mosaic: tiles of 64x64, ceil(sqrt(N))
per row, the CSA header's NumberOfImagesInMosaic and Siemens' (0019,100a) set to N. The rest of
the header (orientation, slice normal, spacing, the mosaic corner as Image Position) is the
template's. unmosaic(dataset) is the inverse, for checking what a reader made of a file.
"""
import copy
import math

import numpy as np
import pydicom


def load_template(path):
    return pydicom.dcmread(path)


def _set_csa_mosaic_count(ds, count):
    # The CSA image header is binary (Siemens "SV10"); the count is stored as text in the
    # element's first item. Patch it in place, keeping every length the same.
    tag = None
    for element in ds:
        if element.tag.group == 0x0029 and "CSA Image Header Info" in element.name:
            tag = element.tag
    if tag is None:
        raise ValueError("template has no CSA image header")
    blob = bytearray(ds[tag].value)
    name = blob.find(b"NumberOfImagesInMosaic")
    if name < 0:
        raise ValueError("CSA header has no NumberOfImagesInMosaic")
    window = blob[name:name + 200]
    old = str(int(ds[0x0019, 0x100A].value)).encode()
    at = window.find(old + b" ")
    if at < 0 or len(str(count)) > len(old) + 1:
        raise ValueError("cannot patch NumberOfImagesInMosaic to %d" % count)
    new = str(count).encode().ljust(len(old))
    blob[name + at:name + at + len(old)] = new
    ds[tag].value = bytes(blob)


def make_mosaic(template, volume, acquisition, path, series_uid=None):
    ds = copy.deepcopy(template)  # a shallow copy would share (and patch) the template's elements
    nx, ny, nz = volume.shape
    per_row = int(math.ceil(math.sqrt(nz)))
    image = np.zeros((per_row * ny, per_row * nx), dtype=np.uint16)
    for k in range(nz):
        r, c = divmod(k, per_row)
        image[r * ny:(r + 1) * ny, c * nx:(c + 1) * nx] = volume[:, :, k].T
    _set_csa_mosaic_count(ds, nz)
    ds[0x0019, 0x100A].value = nz
    ds.Rows, ds.Columns = image.shape
    ds.PixelData = image.tobytes()
    ds.AcquisitionNumber = acquisition
    ds.InstanceNumber = acquisition
    if series_uid:
        ds.SeriesInstanceUID = series_uid
    ds.save_as(path, write_like_original=True)


def unmosaic(ds):
    count = int(ds[0x0019, 0x100A].value)
    per_row = int(math.ceil(math.sqrt(count)))
    pixels = ds.pixel_array
    ny, nx = pixels.shape[0] // per_row, pixels.shape[1] // per_row
    volume = np.zeros((nx, ny, count), dtype=pixels.dtype)
    for k in range(count):
        r, c = divmod(k, per_row)
        volume[:, :, k] = pixels[r * ny:(r + 1) * ny, c * nx:(c + 1) * nx].T
    return volume
