#ifndef vtkNeuroGlowReader_h
#define vtkNeuroGlowReader_h
// ParaView-facing reader of NIfTI (glue over Logic/Core's ReadNifti) and of a DICOM T1 (glue
// over Logic/Intake's ReadAnatomy: a file of the series, its folder or a DICOMDIR). Its output
// sits at the RAS world position `neuroglow info` reports: origin, spacing and the direction
// matrix come from the header's orientation. A 4D file gives one time step per volume at
// t = index * TR (seconds); several 3D files give one time step per file. Several files of one
// DICOM series (the file dialog groups IM0001.dcm, IM0002.dcm, ...) are that one T1.
// A DICOM T1's patient and series (AnatomyIdentity) are in the output's field data
// (PatientName, PatientID, SeriesDescription, SeriesNumber) and in the getters below.

#include "NeuroGlowReaderModule.h"
#include "vtkImageAlgorithm.h"

#include <memory>
#include <string>
#include <vector>

class NEUROGLOWREADER_EXPORT vtkNeuroGlowReader : public vtkImageAlgorithm
{
public:
  static vtkNeuroGlowReader* New();
  vtkTypeMacro(vtkNeuroGlowReader, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  void AddFileName(const char* name);
  void RemoveAllFileNames();
  void SetFileName(const char* name);
  int GetNumberOfFileNames() const;
  const char* GetFileName(int i) const;

  /// Whether the file looks like NIfTI-1 or DICOM, or is a DICOMDIR (ParaView's reader
  /// factory asks this).
  int CanReadFile(const char* name);

  /// The DICOM T1's patient and series as its files say; empty (SeriesNumber -1) for NIfTI.
  const char* GetPatientName();
  const char* GetPatientID();
  const char* GetSeriesDescription();
  int GetSeriesNumber();

  /// The last error, one line, or empty.
  const char* GetLastError() const { return this->LastError.c_str(); }

protected:
  vtkNeuroGlowReader();
  ~vtkNeuroGlowReader() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkNeuroGlowReader(const vtkNeuroGlowReader&) = delete;
  void operator=(const vtkNeuroGlowReader&) = delete;

  struct Loaded;
  bool Load();
  void LoadDicom(Loaded& loaded) const;
  void LoadNifti(Loaded& loaded) const;

  std::vector<std::string> FileNames;
  std::unique_ptr<Loaded> Cache;        // the files as last read, kept until the names change
  std::vector<std::string> FailedNames; // names whose failure was reported (once)
  std::string LastError;
};

#endif
