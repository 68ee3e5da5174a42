#pragma once
// What a "NeuroGlow Volume" representation reports to the client, gathered from the
// processes that draw (ParaView's information mechanism: a representation's information
// properties are answered by its client-side copy, which, connected to a pvserver, holds no
// data and no lighting). Gathered over every server process: whether a newer own lighting
// waits to be drawn (any process), and how the processes draw the T1 (RenderingNote of each,
// distinct notes joined by "; ").

#include "NeuroGlowRepresentationModule.h" // for export macro

#include <vtkPVInformation.h>

#include <string>

class NEUROGLOWREPRESENTATION_EXPORT vtkNeuroGlowRenderingInformation : public vtkPVInformation
{
public:
  static vtkNeuroGlowRenderingInformation* New();
  vtkTypeMacro(vtkNeuroGlowRenderingInformation, vtkPVInformation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// From a vtkNeuroGlowVolumeRepresentation, or a composite representation whose active one it is.
  void CopyFromObject(vtkObject* object) override;
  void AddInformation(vtkPVInformation* other) override;
  void CopyToStream(vtkClientServerStream* stream) override;
  void CopyFromStream(const vtkClientServerStream* stream) override;

  int GetLightingToDraw() const { return this->LightingToDraw; }
  const char* GetRenderingNote() const { return this->RenderingNote.c_str(); }

protected:
  vtkNeuroGlowRenderingInformation() = default;
  ~vtkNeuroGlowRenderingInformation() override = default;

private:
  vtkNeuroGlowRenderingInformation(const vtkNeuroGlowRenderingInformation&) = delete;
  void operator=(const vtkNeuroGlowRenderingInformation&) = delete;

  int LightingToDraw = 0;
  std::string RenderingNote;
};
