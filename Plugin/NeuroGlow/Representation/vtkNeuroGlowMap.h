#ifndef vtkNeuroGlowMap_h
#define vtkNeuroGlowMap_h
// An activity map (vtkImageData on the fMRI grid, RAS world) that carries the lighting its
// owner computed for it (a live session: AL, cE, AE; Logic/Illumination's GlowLight). The
// NeuroGlow Volume representation draws that lighting rather than lighting the map again, so
// the glow has one owner. It passes through ParaView's pipeline like any image (post filters
// copy a data object with NewInstance and ShallowCopy, which keep the lighting).

#include "NeuroGlowRepresentationModule.h" // for export macro

#include <vtkImageData.h>

#ifndef __VTK_WRAP__
#include <memory>
namespace neuroglow
{
struct GlowLight;
}
#endif

class NEUROGLOWREPRESENTATION_EXPORT vtkNeuroGlowMap : public vtkImageData
{
public:
  static vtkNeuroGlowMap* New();
  vtkTypeMacro(vtkNeuroGlowMap, vtkImageData);
  void PrintSelf(ostream& os, vtkIndent indent) override;

#ifndef __VTK_WRAP__
  /// The lighting computed for this map (null: none; the representation then lights it).
  void SetLight(std::shared_ptr<const neuroglow::GlowLight> light);
  const std::shared_ptr<const neuroglow::GlowLight>& GetLight() const
  {
    return this->Light;
  }
#endif

  void ShallowCopy(vtkDataObject* source) override;
  void DeepCopy(vtkDataObject* source) override;
  void Initialize() override;

protected:
  vtkNeuroGlowMap();
  ~vtkNeuroGlowMap() override;

private:
  vtkNeuroGlowMap(const vtkNeuroGlowMap&) = delete;
  void operator=(const vtkNeuroGlowMap&) = delete;

#ifndef __VTK_WRAP__
  std::shared_ptr<const neuroglow::GlowLight> Light;
#endif
};

#endif
