#ifndef vtkNeuroGlowReader_h
#define vtkNeuroGlowReader_h
// ParaView-facing NIfTI reader (glue over Logic/Core's ReadNifti). Its output sits at the
// RAS world position `neuroglow info` reports: origin, spacing and the direction matrix
// come from the header's orientation. A 4D file gives one time step per volume at
// t = index * TR (seconds); several 3D files give one time step per file.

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

  /// Whether the file looks like NIfTI-1 (ParaView's reader factory asks this).
  int CanReadFile(const char* name);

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

  bool Load();

  struct Loaded;
  std::vector<std::string> FileNames;
  std::unique_ptr<Loaded> Cache;        // the files as last read, kept until the names change
  std::vector<std::string> FailedNames; // names whose failure was reported (once)
  std::string LastError;
};

#endif
