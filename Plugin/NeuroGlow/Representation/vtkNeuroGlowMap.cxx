#include "vtkNeuroGlowMap.h"

#include "GlowLight.h"

#include <vtkObjectFactory.h>

vtkStandardNewMacro(vtkNeuroGlowMap);

vtkNeuroGlowMap::vtkNeuroGlowMap() = default;
vtkNeuroGlowMap::~vtkNeuroGlowMap() = default;

void vtkNeuroGlowMap::SetLight(std::shared_ptr<const neuroglow::GlowLight> light)
{
  if (light != this->Light)
  {
    this->Light = std::move(light);
    this->Modified();
  }
}

void vtkNeuroGlowMap::SetShownT1(std::shared_ptr<const neuroglow::Volume> t1)
{
  if (t1 != this->ShownT1)
  {
    this->ShownT1 = std::move(t1);
    this->Modified();
  }
}

void vtkNeuroGlowMap::ShallowCopy(vtkDataObject* source)
{
  this->Superclass::ShallowCopy(source);
  auto* map = vtkNeuroGlowMap::SafeDownCast(source);
  this->Light = map ? map->Light : nullptr; // immutable: shared, never copied
  this->ShownT1 = map ? map->ShownT1 : nullptr;
}

void vtkNeuroGlowMap::DeepCopy(vtkDataObject* source)
{
  this->Superclass::DeepCopy(source);
  auto* map = vtkNeuroGlowMap::SafeDownCast(source);
  this->Light = map ? map->Light : nullptr;
  this->ShownT1 = map ? map->ShownT1 : nullptr;
}

void vtkNeuroGlowMap::Initialize()
{
  this->Superclass::Initialize();
  this->Light.reset();
  this->ShownT1.reset();
}

void vtkNeuroGlowMap::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Light: " << (this->Light ? "map " + std::to_string(this->Light->mapId) : std::string("none"))
     << "\n";
}
