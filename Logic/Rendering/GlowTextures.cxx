#include "GlowTextures.h"

#include "InputError.h"

#include <vtkOpenGLRenderWindow.h>
#include <vtkTextureObject.h>

namespace neuroglow
{

namespace
{
constexpr int Components[GlowTextures::Kinds] = { 1, 3, 3 };
constexpr const char* Names[GlowTextures::Kinds] = { "AL", "AE", "cE" };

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
} // namespace

GlowTextures::GlowTextures() = default;
GlowTextures::~GlowTextures() = default;

bool GlowTextures::SetContext(vtkOpenGLRenderWindow* window)
{
  if (window == this->Context && this->Textures[0])
  {
    return false;
  }
  this->Context = window;
  for (int k = 0; k < Kinds; ++k)
  {
    this->Textures[k] = NewTexture(window);
    this->Upload(static_cast<Kind>(k), nullptr);
  }
  return true;
}

void GlowTextures::Upload(Kind kind, const Volume* volume)
{
  const int n = Components[kind];
  if (!volume || volume->Empty())
  {
    // One neutral texel: AL = 1 (lit as in empty space), no emission.
    float neutral[3] = { kind == AmbientLight ? 1.0f : 0.0f, 0.0f, 0.0f };
    this->Textures[kind]->Create3DFromRaw(1, 1, 1, n, VTK_FLOAT, neutral);
    return;
  }
  if (volume->GetComponents() != n)
  {
    throw InputError(std::string("glow mapper: ") + Names[kind] + " must have " + std::to_string(n) +
      " component(s), not " + std::to_string(volume->GetComponents()));
  }
  const auto& d = volume->GetGeometry().dims;
  // VTK takes a non-const pointer but only reads from it.
  if (!this->Textures[kind]->Create3DFromRaw(static_cast<unsigned>(d[0]), static_cast<unsigned>(d[1]),
        static_cast<unsigned>(d[2]), n, VTK_FLOAT, const_cast<float*>(volume->Data().data())))
  {
    throw InputError(std::string("glow mapper: could not create the ") + Names[kind] + " texture of " +
      std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]) +
      " voxels (out of graphics memory?)");
  }
}

void GlowTextures::Activate()
{
  for (auto& t : this->Textures)
  {
    t->Activate();
  }
}

void GlowTextures::Deactivate()
{
  for (auto& t : this->Textures)
  {
    t->Deactivate();
  }
}

int GlowTextures::Unit(Kind kind) const
{
  return this->Textures[kind]->GetTextureUnit();
}

void GlowTextures::ReleaseGraphicsResources(vtkWindow* window)
{
  for (auto& t : this->Textures)
  {
    if (t)
    {
      t->ReleaseGraphicsResources(window);
    }
    t = nullptr;
  }
  this->Context = nullptr;
}

} // namespace neuroglow
