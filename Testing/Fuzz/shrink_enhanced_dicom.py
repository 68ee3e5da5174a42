#!/usr/bin/python3
"""A small seed from a real enhanced (multi-frame) MR DICOM: its first FRAMES frames, each
cut to its top-left SIZE x SIZE pixels (the corner keeps every frame's position, so the
geometry stays the scanner's). A 23 MB file as a seed would slow every fuzz execution.
Usage: shrink_enhanced_dicom.py IN.dcm OUT.dcm [FRAMES] [SIZE]"""
import sys

import pydicom

src, dst = sys.argv[1], sys.argv[2]
frames = int(sys.argv[3]) if len(sys.argv) > 3 else 3
size = int(sys.argv[4]) if len(sys.argv) > 4 else 32
ds = pydicom.dcmread(src)
pixels = ds.pixel_array[:frames, :size, :size].copy()
ds.PerFrameFunctionalGroupsSequence = ds.PerFrameFunctionalGroupsSequence[:frames]
ds.NumberOfFrames = frames
ds.Rows, ds.Columns = pixels.shape[1], pixels.shape[2]
ds.PixelData = pixels.tobytes()
ds.save_as(dst)
