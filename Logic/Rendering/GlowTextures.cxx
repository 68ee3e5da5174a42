#include "GlowTextures.h"

#include "InputError.h"

#include <vtkOpenGLRenderWindow.h>
#include <vtkTextureObject.h>

#include <algorithm>
#include <cmath>

namespace neuroglow
{

EmissionLookup EmissionLookup::FromTransferFunction(const TransferFunction& tf, int nodes)
{
  EmissionLookup lookup;
  nodes = std::max(nodes, 2);
  const auto range = tf.Range();
  lookup.lo = range[0];
  lookup.hi = range[1] > range[0] ? range[1] : range[0] + 1.0;
  lookup.rgb.resize(static_cast<std::size_t>(nodes) * 3);
  const double step = (lookup.hi - lookup.lo) / (nodes - 1);
  for (int n = 0; n < nodes; ++n)
  {
    const double x = lookup.lo + n * step;
    const double a = tf.Opacity(x);
    const auto c = tf.Color(x);
    for (int k = 0; k < 3; ++k)
    {
      lookup.rgb[3 * static_cast<std::size_t>(n) + k] = static_cast<float>(c[k] * a);
    }
  }
  // Node n sits at the centre of texel n: u = (n + 0.5) / nodes with n = (x - lo) / step.
  lookup.scaleBias[0] = 1.0 / (step * nodes);
  lookup.scaleBias[1] = (0.5 - lookup.lo / step) / nodes;
  return lookup;
}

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
  this->Activity = NewTexture(window);
  this->EmissionTable = NewTexture(window);
  this->ClearLightEmission();
  Geometry one;
  one.dims = { 1, 1, 1 };
  std::vector<float> zero(1, 0.0f);
  Create3D(this->Activity, one, 1, zero);
  std::vector<float> dark(3, 0.0f);
  this->EmissionTable->Create2DFromRaw(1, 1, 3, VTK_FLOAT, dark.data());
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

void GlowTextures::UploadActivity(const Volume& activity, float belowRange)
{
  std::vector<float> values = activity.Data();
  std::replace_if(values.begin(), values.end(), [](float x) { return !std::isfinite(x); }, belowRange);
  Create3D(this->Activity, activity.GetGeometry(), 1, values);
}

void GlowTextures::UploadEmissionTable(const EmissionLookup& lookup)
{
  auto rgb = lookup.rgb;
  this->EmissionTable->Create2DFromRaw(static_cast<unsigned>(rgb.size() / 3), 1, 3, VTK_FLOAT, rgb.data());
}

void GlowTextures::Activate()
{
  this->LightEmission->Activate();
  this->Activity->Activate();
  this->EmissionTable->Activate();
}

void GlowTextures::Deactivate()
{
  this->LightEmission->Deactivate();
  this->Activity->Deactivate();
  this->EmissionTable->Deactivate();
}

int GlowTextures::LightEmissionUnit() const
{
  return this->LightEmission->GetTextureUnit();
}
int GlowTextures::ActivityUnit() const
{
  return this->Activity->GetTextureUnit();
}
int GlowTextures::EmissionTableUnit() const
{
  return this->EmissionTable->GetTextureUnit();
}

void GlowTextures::ReleaseGraphicsResources(vtkWindow* window)
{
  for (vtkTextureObject* t : { this->LightEmission.Get(), this->Activity.Get(), this->EmissionTable.Get() })
  {
    if (t)
    {
      t->ReleaseGraphicsResources(window);
    }
  }
  this->LightEmission = nullptr;
  this->Activity = nullptr;
  this->EmissionTable = nullptr;
  this->Context = nullptr;
}

} // namespace neuroglow
