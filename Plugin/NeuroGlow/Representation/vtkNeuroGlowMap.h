#ifndef vtkNeuroGlowMap_h
#define vtkNeuroGlowMap_h
// An activity map (vtkImageData on the fMRI grid, RAS world) that carries the lighting its
// owner computed for it (a live session: AL, cE, AE; Logic/Illumination's GlowLight). The
// NeuroGlow Volume representation draws that lighting rather than lighting the map again, so
// the glow has one owner. It passes through ParaView's pipeline like any image (post filters
// copy a data object with NewInstance and ShallowCopy, which keep the lighting). It also
// carries the T1 that lighting was computed on (a session's brain alone, when it extracted the
// brain): the representation draws that T1, so what is lit is what is shown.

#include "NeuroGlowRepresentationModule.h" // for export macro

#include <vtkImageData.h>

#ifndef __VTK_WRAP__
#include <memory>
namespace neuroglow
{
struct GlowLight;
class Volume;
} // namespace neuroglow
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
  /// The T1 (its grid, RAS) the owner lights and shows (null: the representation's own input).
  void SetShownT1(std::shared_ptr<const neuroglow::Volume> t1);
  const std::shared_ptr<const neuroglow::Volume>& GetShownT1() const
  {
    return this->ShownT1;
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
  std::shared_ptr<const neuroglow::Volume> ShownT1;
#endif
};

#endif
