#include "GlowTextures.h"

#include "InputError.h"

#include <vtkOpenGLRenderWindow.h>
#include <vtkTextureObject.h>

#include <algorithm>
#include <cmath>

namespace neuroglow
{

namespace
{
vtkSmartPointer<vtkTextureObject> NewTexture(vtkOpenGLRenderWindow* window)
{
  auto t = vtkSmartPointer<vtkTextureObject>::New();
  t->SetContext(window);
  t->SetMinificationFilter(vtkTextureObject::Linear);
  t->SetMagnificationFilter(vtkTextureObject::Linear);
  t->SetWrapS(vtkTextureObject::ClampToEdge);
  t->SetWrapT(vtkTextureObject::ClampToEdge);
  t->SetWrapR(vtkTextureObject::ClampToEdge);
  return t;
}

void Create3D(vtkTextureObject* t, const Geometry& g, int components, std::vector<float>& data)
{
  if (!t->Create3DFromRaw(static_cast<unsigned>(g.dims[0]), static_cast<unsigned>(g.dims[1]),
        static_cast<unsigned>(g.dims[2]), components, VTK_FLOAT, data.data()))
  {
    throw InputError("glow mapper: could not create a " + std::to_string(g.dims[0]) + "x" +
      std::to_string(g.dims[1]) + "x" + std::to_string(g.dims[2]) + " texture (out of graphics memory?)");
  }
}
} // namespace

GlowTextures::GlowTextures() = default;
GlowTextures::~GlowTextures() = default;

bool GlowTextures::SetContext(vtkOpenGLRenderWindow* window)
{
  if (window == this->Context && this->LightEmission)
  {
    return false;
  }
  this->Context = window;
  this->LightEmission = NewTexture(window);
  this->Emission = NewTexture(window);
  this->ClearLightEmission();
  this->UploadEmission(Volume());
  return true;
}

void GlowTextures::ClearLightEmission()
{
  Geometry one;
  one.dims = { 1, 1, 1 };
  std::vector<float> lit{ 0.0f, 0.0f, 0.0f, 1.0f };
  Create3D(this->LightEmission, one, 4, lit);
}

void GlowTextures::UploadLightEmission(const Volume& light, const Volume* glow)
{
  const Geometry& g = light.GetGeometry();
  if (glow && (glow->GetComponents() != 3 || !glow->GetGeometry().SameGrid(g)))
  {
    throw InputError("glow mapper: AE must be RGB on the AL grid");
  }
  std::vector<float> packed(light.Data().size() * 4);
  const auto& al = light.Data();
  for (std::size_t v = 0; v < al.size(); ++v)
  {
    for (int c = 0; c < 3; ++c)
    {
      packed[4 * v + c] = glow ? glow->Data()[3 * v + c] : 0.0f;
    }
    packed[4 * v + 3] = al[v];
  }
  Create3D(this->LightEmission, g, 4, packed);
}

void GlowTextures::UploadEmission(const Volume& emission)
{
  if (emission.Empty())
  {
    Geometry one;
    one.dims = { 1, 1, 1 };
    std::vector<float> dark(3, 0.0f);
    Create3D(this->Emission, one, 3, dark);
    return;
  }
  if (emission.GetComponents() != 3)
  {
    throw InputError("glow mapper: cE must be RGB");
  }
  std::vector<float> rgb = emission.Data();
  Create3D(this->Emission, emission.GetGeometry(), 3, rgb);
}

void GlowTextures::Activate()
{
  this->LightEmission->Activate();
  this->Emission->Activate();
}

void GlowTextures::Deactivate()
{
  this->LightEmission->Deactivate();
  this->Emission->Deactivate();
}

int GlowTextures::LightEmissionUnit() const
{
  return this->LightEmission->GetTextureUnit();
}
int GlowTextures::EmissionUnit() const
{
  return this->Emission->GetTextureUnit();
}

void GlowTextures::ReleaseGraphicsResources(vtkWindow* window)
{
  for (vtkTextureObject* t : { this->LightEmission.Get(), this->Emission.Get() })
  {
    if (t)
    {
      t->ReleaseGraphicsResources(window);
    }
  }
  this->LightEmission = nullptr;
  this->Emission = nullptr;
  this->Context = nullptr;
}

} // namespace neuroglow
