#include "vtkNeuroGlowRenderingInformation.h"

#include "vtkNeuroGlowVolumeRepresentation.h"

#include <vtkClientServerStream.h>
#include <vtkCompositeRepresentation.h>
#include <vtkObjectFactory.h>

vtkStandardNewMacro(vtkNeuroGlowRenderingInformation);

void vtkNeuroGlowRenderingInformation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "LightingToDraw: " << this->LightingToDraw << "\n"
     << indent << "RenderingNote: " << this->RenderingNote << "\n";
}

void vtkNeuroGlowRenderingInformation::CopyFromObject(vtkObject* object)
{
  auto* composite = vtkCompositeRepresentation::SafeDownCast(object);
  auto* representation = vtkNeuroGlowVolumeRepresentation::SafeDownCast(
    composite ? static_cast<vtkObject*>(composite->GetActiveRepresentation()) : object);
  this->LightingToDraw = representation ? representation->GetLightingToDraw() : 0;
  this->RenderingNote = representation ? representation->GetRenderingNote() : "";
}

void vtkNeuroGlowRenderingInformation::AddInformation(vtkPVInformation* other)
{
  auto* from = vtkNeuroGlowRenderingInformation::SafeDownCast(other);
  if (!from)
  {
    return;
  }
  this->LightingToDraw = this->LightingToDraw || from->LightingToDraw;
  if (!from->RenderingNote.empty() && this->RenderingNote.find(from->RenderingNote) == std::string::npos)
  {
    this->RenderingNote += (this->RenderingNote.empty() ? "" : "; ") + from->RenderingNote;
  }
}

void vtkNeuroGlowRenderingInformation::CopyToStream(vtkClientServerStream* stream)
{
  stream->Reset();
  *stream << vtkClientServerStream::Reply << this->LightingToDraw << this->RenderingNote.c_str()
          << vtkClientServerStream::End;
}

void vtkNeuroGlowRenderingInformation::CopyFromStream(const vtkClientServerStream* stream)
{
  const char* note = nullptr;
  stream->GetArgument(0, 0, &this->LightingToDraw);
  stream->GetArgument(0, 1, &note);
  this->RenderingNote = note ? note : "";
}
