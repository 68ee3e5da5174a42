#pragma once
// DICOM files of one derived series (DCMTK): a map on the T1 grid as MR Image Storage, one
// int16 file per slice with RescaleSlope/Intercept giving the statistic back; an RGB volume
// on the T1 grid (the fusion) and a flat RGB picture (a capture) as Secondary Capture.
// Every file carries the T1's patient, study and Frame of Reference UID (DerivedSeries),
// ImageType DERIVED\SECONDARY and the series' own new UID, so a PACS files it in the T1's
// study and a navigation system places it in the T1's space.
// Geometry: the volume's RAS grid (Volume.h) written as DICOM's LPS mm: a slice is a k plane,
// its rows run along i (columns of the image) and its columns along j, as the intake reads a
// classic series (DicomSliceStack), so a T1 read from DICOM is written back on its own slices.
// i and j are first reversed where needed (DisplayOriented) so that a viewer showing the pixels
// as stored sees them as a scanner writes them: rows toward the patient's left, columns toward
// posterior (axial) or the feet (sagittal, coronal). A NIfTI T1's RAS grid would otherwise show
// upside down and mirrored. Same voxels, same world points.

#include "DicomIdentity.h"
#include "SliceMosaic.h"
#include "Volume.h"

#include <string>
#include <vector>

namespace neuroglow
{

/// What a derived series shares with its T1 (patient, study, frame of reference) and what is
/// its own.
struct DerivedSeries
{
  DicomIdentity study;           // patient and study modules, frameOfReferenceUid, institution
  std::string seriesInstanceUid; // new for each series (NewDicomUid)
  long seriesNumber = 0;
  std::string seriesDescription;     // what a PACS list shows: at most 64 characters
  std::string derivationDescription; // how the series was made, for the reader of the header
};

/// One file written: its path and the UIDs a PACS files it under.
struct WrittenInstance
{
  std::string file;
  std::string sopClassUid, sopInstanceUid;
};

/// value = slope * stored + intercept for int16 storage: intercept 0 (a statistic's 0 stays
/// stored 0) and the largest |value| stored as 32000, so every value is held within
/// max|value| / 64000 (1.6e-5 of the range; the brief's bound is 1e-3).
struct Int16Rescale
{
  double slope = 1.0, intercept = 0.0;
  short Store(float value) const;
};
Int16Rescale ChooseInt16Rescale(const std::vector<float>& values);

/// The same voxels at the same world points (RAS mm), i and/or j reversed so that i points
/// toward the patient's left and j toward posterior or the feet, by each axis' dominant
/// patient direction (LPS +x, +y; -z).
Volume DisplayOriented(const Volume& volume);

/// A new globally unique DICOM UID (DCMTK's generator under its site root).
std::string NewDicomUid();

/// The local date or time now in DICOM's DA or TM form (strftime `format`: "%Y%m%d", "%H%M%S").
std::string LocalNow(const char* format);

class DicomSeriesWriter
{
public:
  /// Files go into `folder` (created), named IM0001.dcm... by instance number.
  DicomSeriesWriter(DerivedSeries series, std::string folder);

  /// A scalar volume (the statistic) as MR Image Storage, one file per k slice, int16 with
  /// the rescale chosen by ChooseInt16Rescale. Throws std::runtime_error naming a file that
  /// cannot be written.
  std::vector<WrittenInstance> WriteMap(const Volume& volume) const;
  /// An RGB volume (3 components, 0..255) as Secondary Capture with the plane's geometry.
  std::vector<WrittenInstance> WriteColour(const Volume& rgb) const;
  /// One picture (rows from the top) as a Secondary Capture file named `name`.
  WrittenInstance WriteCapture(const MosaicImage& image, const std::string& name) const;

  const DerivedSeries& Series() const { return this->Identity; }

private:
  DerivedSeries Identity;
  std::string Folder;
};

} // namespace neuroglow
