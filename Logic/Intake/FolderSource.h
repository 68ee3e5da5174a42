#pragma once
// `folder:DIR`: a scanner's real-time export folder. Files already there and files that
// arrive are read once each: Siemens mosaic, enhanced multi-frame and classic slice DICOM, and
// NIfTI (.nii, .nii.gz) with one volume per file. A file counts as complete when its writer
// closed it or renamed it into the folder (inotify), or when its size stopped changing (the
// polling fallback), and it parses; a file that still does not parse once it has been stable
// for `settle` seconds is refused with its reason. Hidden and temporary names (.x, *.tmp,
// *.part, *~) are left alone until renamed. Volumes come out in acquisition order (see
// AcquisitionOrder), one series and one grid per run (see SeriesGuard). DICOM series the
// scanner derived (motion-corrected copies, phase images, localisers) are left out, each said
// once in the log, unless chosen (SeriesChoice).
//
// Options: poll=1 (no inotify), gap_wait=S (default 2 s), settle=S (default 2 s),
// slices=N (classic slice series without Images in Acquisition), interval=S (rescan period,
// default 0.1 s when polling, 0.25 s with inotify), series=N|TEXT (the DICOM series to take, by
// Series Number or Series Description, spaces allowed, no '&').

#include "Source.h"

namespace neuroglow
{

class FolderSource final : public ThreadedSource
{
public:
  /// Throws InputError on unknown options.
  explicit FolderSource(const SourceUri& uri);
  ~FolderSource() override;

  std::string Describe() const override { return "folder:" + this->Folder; }

private:
  void Prepare() override;
  void Run(VolumeSink& sink) override;

  std::string Folder;
  bool Poll = false;
  double GapWait = 2.0, Settle = 2.0, Interval = 0.0;
  long Slices = 0;
  std::string Series; // the chosen series (SeriesChoice); empty: none chosen
};

/// `uri` with the folder source's series=`series` option added (unchanged when `series` is
/// empty or `uri` is not a folder: source; InputError for a series holding '&'), for hosts whose operator chooses the
/// series apart from the source (the CLI's --series, the panel's Series field).
std::string ChooseSeriesInUri(const std::string& uri, const std::string& series);

/// True for the names of NIfTI files (.nii, .nii.gz).
bool IsNiftiFileName(const std::string& name);

/// The acquisition number in a volume file's name: the last run of digits before the
/// extension ("run1_vol0042.nii.gz" -> 42); -1 when there is none.
long IndexFromFileName(const std::string& name);

} // namespace neuroglow
