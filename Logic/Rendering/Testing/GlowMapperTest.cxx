// Image tests of the glow mapper on phantoms with known answers and on the real Colin27 T1.
// Each renders offscreen (Xvfb, Mesa llvmpipe), checks what the picture must show, and
// compares the picture with its baseline (Baselines/, regenerate with
// NEUROGLOW_WRITE_BASELINES=1 after a deliberate change and look at them).
#include "AtlasLabels.h"
#include "GlowLightingWorker.h"
#include "LaoReference.h"
#include "NiftiIO.h"
#include "TestData.h"
#include "TransferFunction.h"
#include "VolumeImageData.h"
#include "vtkNeuroGlowVolumeMapper.h"

#include <gtest/gtest.h>

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPiecewiseFunction.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkPointData.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>
#include <vtkWindowToImageFilter.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>

using namespace neuroglow;

namespace
{

/// A cubic grid of n^3 voxels of `mm`, centred on the world origin.
Geometry CentredGrid(int nx, int ny, int nz, double mm)
{
  Geometry g;
  g.dims = { nx, ny, nz };
  g.spacing = { mm, mm, mm };
  g.origin = { -(nx - 1) * mm / 2.0, -(ny - 1) * mm / 2.0, -(nz - 1) * mm / 2.0 };
  return g;
}

/// Fills a volume from a function of the world position (mm).
Volume Phantom(const Geometry& g, const std::function<float(const Eigen::Vector3d&)>& value)
{
  Volume v(g);
  for (int k = 0; k < g.dims[2]; ++k)
  {
    for (int j = 0; j < g.dims[1]; ++j)
    {
      for (int i = 0; i < g.dims[0]; ++i)
      {
        v.At(i, j, k) = value(g.IndexToWorld(Eigen::Vector3d(i, j, k)));
      }
    }
  }
  return v;
}

/// A transfer function from (value, r, g, b, alpha) nodes, opacity per mm.
TransferFunction Tf(std::initializer_list<std::array<double, 5>> nodes)
{
  vtkNew<vtkColorTransferFunction> color;
  vtkNew<vtkPiecewiseFunction> opacity;
  for (const auto& n : nodes)
  {
    color->AddRGBPoint(n[0], n[1], n[2], n[3]);
    opacity->AddPoint(n[0], n[4]);
  }
  return TransferFunction::FromFunctions(color, opacity, 1.0);
}

/// The usual emission for the phantoms: orange, dark below 0.3, 1 per mm at 1.
TransferFunction OrangeEmission()
{
  return Tf({ { 0.0, 1.0, 0.3, 0.0, 0.0 }, { 0.3, 1.0, 0.3, 0.0, 0.0 }, { 1.0, 1.0, 0.3, 0.0, 1.0 } });
}

struct Scene
{
  Volume t1;
  TransferFunction tf;
  std::optional<Volume> activity;
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
  TransferFunction emissionTf = OrangeEmission();
  std::function<void(vtkNeuroGlowVolumeMapper*)> configure;
  Eigen::Vector3d viewDirection{ 0.0, 0.0, -1.0 }; // the camera looks along this
  Eigen::Vector3d viewUp{ 0.0, 1.0, 0.0 };
  int width = 160, height = 160;
  double halfHeightMm = 0.0; // parallel projection; 0: fit the T1
  bool shade = false;
};

/// A rendered picture with the projection that made it (for world -> pixel).
struct Picture
{
  vtkSmartPointer<vtkImageData> pixels;
  Eigen::Matrix4d worldToNdc = Eigen::Matrix4d::Identity();
  int width = 0, height = 0;
  int ambientLightComputations = 0;

  /// RGB in [0, 1], averaged over a (2r+1)^2 block around pixel (x, y) (y up).
  Eigen::Vector3d At(int x, int y, int r = 1) const
  {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (int yy = std::max(0, y - r); yy <= std::min(this->height - 1, y + r); ++yy)
    {
      for (int xx = std::max(0, x - r); xx <= std::min(this->width - 1, x + r); ++xx)
      {
        const auto* p = static_cast<unsigned char*>(this->pixels->GetScalarPointer(xx, yy, 0));
        sum += Eigen::Vector3d(p[0], p[1], p[2]) / 255.0;
        ++n;
      }
    }
    return sum / n;
  }
  Eigen::Vector3d AtWorld(const Eigen::Vector3d& world, int r = 1) const
  {
    const Eigen::Vector2d p = this->Project(world);
    return this->At(static_cast<int>(std::lround(p[0])), static_cast<int>(std::lround(p[1])), r);
  }
  /// Pixel coordinates (x right, y up; pixel centres at integers) of a world point.
  Eigen::Vector2d Project(const Eigen::Vector3d& world) const
  {
    const Eigen::Vector4d ndc = this->worldToNdc * world.homogeneous();
    return { (ndc[0] / ndc[3] + 1.0) * 0.5 * this->width - 0.5, (ndc[1] / ndc[3] + 1.0) * 0.5 * this->height - 0.5 };
  }
  /// Sum over the picture of the glow's signature, max(0, r - b) (the phantoms' anatomy is grey).
  double TotalGlow() const
  {
    double sum = 0.0;
    for (int y = 0; y < this->height; ++y)
    {
      for (int x = 0; x < this->width; ++x)
      {
        const auto* p = static_cast<unsigned char*>(this->pixels->GetScalarPointer(x, y, 0));
        sum += std::max(0.0, (p[0] - p[2]) / 255.0);
      }
    }
    return sum;
  }
  /// Pixel centroid of the glow's signature above `floor`.
  Eigen::Vector2d GlowCentroid(double floor = 0.1) const
  {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double weight = 0.0;
    for (int y = 0; y < this->height; ++y)
    {
      for (int x = 0; x < this->width; ++x)
      {
        const auto* p = static_cast<unsigned char*>(this->pixels->GetScalarPointer(x, y, 0));
        const double w = std::max(0.0, (p[0] - p[2]) / 255.0 - floor);
        sum += w * Eigen::Vector2d(x, y);
        weight += w;
      }
    }
    return weight > 0.0 ? Eigen::Vector2d(sum / weight) : Eigen::Vector2d(-1.0, -1.0);
  }
};

/// One offscreen window for the whole test program: X servers do not like hundreds of
/// windows opened and closed in a row, and one context is what an application has.
vtkRenderWindow* SharedWindow(vtkRenderer*& renderer)
{
  static vtkSmartPointer<vtkRenderWindow> window;
  static vtkSmartPointer<vtkRenderer> shared;
  if (!window)
  {
    window = vtkSmartPointer<vtkRenderWindow>::New();
    window->SetOffScreenRendering(1);
    shared = vtkSmartPointer<vtkRenderer>::New();
    shared->SetBackground(0.0, 0.0, 0.0);
    window->AddRenderer(shared);
  }
  renderer = shared;
  return window;
}

Picture Render(const Scene& scene)
{
  Picture picture;
  picture.width = scene.width;
  picture.height = scene.height;
  vtkNew<vtkVolumeProperty> property;
  property->SetColor(scene.tf.GetColorFunction());
  property->SetScalarOpacity(scene.tf.GetOpacityFunction());
  property->SetScalarOpacityUnitDistance(scene.tf.GetUnitDistanceMm());
  property->SetInterpolationTypeToLinear();
  property->SetShade(scene.shade ? 1 : 0);
  property->SetAmbient(0.3);
  property->SetDiffuse(0.6);
  property->SetSpecular(0.2);
  property->SetSpecularPower(10.0);

  vtkNew<vtkNeuroGlowVolumeMapper> mapper;
  mapper->SetInputData(ToImageData(scene.t1, "T1"));
  mapper->InteractiveAdjustSampleDistancesOff();
  mapper->SetAutoAdjustSampleDistances(0);
  mapper->SetSampleDistance(1.0);
  mapper->SetLaoRays(16);
  mapper->SetLaoRadiusMm(8.0);
  mapper->SetLaoSteps(16);
  // The lighting as a live session computes it: on its own worker, from what the mapper says
  // it draws with (its first frame), then drawn finished.
  auto lighting = GlowLightingWorker::Start();
  lighting->SetAnatomy(std::make_shared<const Volume>(scene.t1));
  if (scene.activity)
  {
    lighting->SetActivity(std::make_shared<const Volume>(*scene.activity), scene.fmriToT1, 0);
    mapper->SetEmissionColor(scene.emissionTf.GetColorFunction());
    mapper->SetEmissionOpacity(scene.emissionTf.GetOpacityFunction());
  }
  mapper->SetLight(lighting->Current());
  if (scene.configure)
  {
    scene.configure(mapper);
  }

  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(property);
  vtkRenderer* renderer = nullptr;
  vtkRenderWindow* window = SharedWindow(renderer);
  renderer->RemoveAllViewProps();
  renderer->AddVolume(volume);
  window->SetSize(scene.width, scene.height);

  const auto b = scene.t1.GetGeometry().WorldBounds();
  const Eigen::Vector3d centre((b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2);
  const Eigen::Vector3d eye = centre - 1000.0 * scene.viewDirection.normalized();
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetFocalPoint(centre.data());
  camera->SetPosition(eye.data());
  camera->SetViewUp(scene.viewUp.data());
  camera->ParallelProjectionOn();
  camera->SetParallelScale(
    scene.halfHeightMm > 0.0 ? scene.halfHeightMm : 0.55 * std::max({ b[1] - b[0], b[3] - b[2], b[5] - b[4] }));
  renderer->ResetCameraClippingRange();
  window->Render();
  EXPECT_TRUE(lighting->WaitUntilIdle(120.0)) << "the lighting did not finish";
  mapper->SetLight(lighting->Current());
  window->Render();

  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->SetInputBufferTypeToRGB();
  grab->Update();
  picture.pixels = vtkSmartPointer<vtkImageData>::New();
  picture.pixels->DeepCopy(grab->GetOutput());
  picture.worldToNdc =
    ToEigen(camera->GetCompositeProjectionTransformMatrix(static_cast<double>(scene.width) / scene.height, -1.0, 1.0));
  picture.ambientLightComputations = lighting->Current()->ambientLightComputations;
  renderer->RemoveAllViewProps();
  return picture;
}

/// Writes the picture for inspection and compares it with its baseline: mean absolute
/// difference <= 2/255 per channel and at most 0.5% of pixels off by more than 24/255.
void CompareWithBaseline(const Picture& picture, const std::string& name)
{
  std::filesystem::create_directories(NEUROGLOW_TEST_OUTPUT_DIR);
  const std::string rendered = std::string(NEUROGLOW_TEST_OUTPUT_DIR) + "/" + name + ".png";
  const std::string baseline = std::string(NEUROGLOW_BASELINE_DIR) + "/" + name + ".png";
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(picture.pixels);
  writer->SetFileName(rendered.c_str());
  writer->Write();
  if (std::getenv("NEUROGLOW_WRITE_BASELINES"))
  {
    writer->SetFileName(baseline.c_str());
    writer->Write();
    return;
  }
  ASSERT_TRUE(std::filesystem::exists(baseline))
    << "no baseline " << baseline << "; look at " << rendered << " and rerun with NEUROGLOW_WRITE_BASELINES=1";
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(baseline.c_str());
  reader->Update();
  vtkImageData* expected = reader->GetOutput();
  int a[3], e[3];
  picture.pixels->GetDimensions(a);
  expected->GetDimensions(e);
  ASSERT_TRUE(a[0] == e[0] && a[1] == e[1]) << name << ": baseline has another size";
  const int components = expected->GetNumberOfScalarComponents();
  double sum = 0.0;
  long far = 0;
  for (int y = 0; y < a[1]; ++y)
  {
    for (int x = 0; x < a[0]; ++x)
    {
      const auto* p = static_cast<unsigned char*>(picture.pixels->GetScalarPointer(x, y, 0));
      const auto* q = static_cast<unsigned char*>(expected->GetScalarPointer(x, y, 0));
      int worst = 0;
      for (int c = 0; c < 3; ++c)
      {
        const int d = std::abs(int(p[c]) - int(q[std::min(c, components - 1)]));
        sum += d;
        worst = std::max(worst, d);
      }
      far += worst > 24 ? 1 : 0;
    }
  }
  const double pixels = static_cast<double>(a[0]) * a[1];
  EXPECT_LE(sum / (3.0 * pixels), 2.0) << name << ": differs from its baseline (see " << rendered << ")";
  EXPECT_LE(far / pixels, 0.005) << name << ": differs from its baseline (see " << rendered << ")";
}

/// The slow, obviously correct reference for one ray: front-to-back compositing of samples
/// every `stepMm` from `entry` along `direction`, exactly the rule the shader follows.
Eigen::Vector3d CompositeRay(const std::function<double(const Eigen::Vector3d&)>& alphaPerStep,
  const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& colour,
  const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& emissionPerMm, const Eigen::Vector3d& entry,
  const Eigen::Vector3d& direction, double lengthMm, double stepMm)
{
  Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
  double opacity = 0.0;
  for (double s = 0.0; s <= lengthMm + 1e-9; s += stepMm)
  {
    const Eigen::Vector3d x = entry + s * direction;
    const double a = alphaPerStep(x);
    rgb += (1.0 - opacity) * (a * colour(x) + stepMm * emissionPerMm(x));
    opacity += (1.0 - opacity) * a;
  }
  return rgb;
}

} // namespace

namespace
{
// The uniform slab with the emitting layer of the test above, and its reference ray's
// pieces: alpha per step, the grey, cE per mm (|z| <= 5.5 mm).
Scene EmittingSlab()
{
  Scene scene;
  scene.t1 = Phantom(CentredGrid(41, 41, 41, 1.0), [](const Eigen::Vector3d&) { return 100.0f; });
  scene.tf = Tf({ { 0.0, 0.6, 0.6, 0.6, 0.05 }, { 200.0, 0.6, 0.6, 0.6, 0.05 } });
  Geometry fov = CentredGrid(12, 12, 3, 4.0);
  fov.spacing[2] = 5.5;
  fov.origin[2] = -5.5;
  scene.activity = Phantom(fov, [](const Eigen::Vector3d&) { return 1.0f; });
  scene.emissionTf = Tf({ { 0.0, 1.0, 0.3, 0.0, 0.1 }, { 1.0, 1.0, 0.3, 0.0, 0.1 } });
  return scene;
}

Eigen::Vector3d SlabEmission(const Eigen::Vector3d& x)
{
  return std::abs(x[2]) <= 5.5 ? Eigen::Vector3d(0.1, 0.03, 0.0) : Eigen::Vector3d::Zero();
}

void ExpectPixel(const Eigen::Vector3d& seen, const Eigen::Vector3d& expected, const char* what)
{
  for (int c = 0; c < 3; ++c)
  {
    EXPECT_NEAR(seen[c], expected[c], 0.015)
      << what << ", channel " << c << ": expected " << expected.transpose() << ", seen " << seen.transpose();
  }
}
} // namespace

TEST(GlowMapper, MatchesTheReferenceCompositingThroughAUniformSlabWithAnEmittingLayer)
{
  // 41 mm of uniform tissue (alpha 0.05 per mm, grey 0.6) and an emitting layer
  // |z| <= 5.5 mm (cE = (0.1, 0.03, 0) per mm), looked through along -z.
  Scene scene = EmittingSlab();
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) { m->AmbientOcclusionOff(); };
  const Picture picture = Render(scene);

  const auto alpha = [](const Eigen::Vector3d&) { return 0.05; };
  const auto grey = [](const Eigen::Vector3d&) { return Eigen::Vector3d(0.6, 0.6, 0.6); };
  // VTK's ray caster takes its first sample one step inside the box of the voxel centres
  // (z = 20 mm here), then one every step to the far side.
  const Eigen::Vector3d expected =
    CompositeRay(alpha, grey, SlabEmission, Eigen::Vector3d(0, 0, 19), Eigen::Vector3d(0, 0, -1), 39.0, 1.0);
  ExpectPixel(picture.AtWorld(Eigen::Vector3d::Zero(), 2), expected, "no LAO");
  // Without the activity the same ray shows the tissue alone.
  scene.activity.reset();
  const Eigen::Vector3d plain = Render(scene).AtWorld(Eigen::Vector3d::Zero(), 2);
  const Eigen::Vector3d tissue = CompositeRay(
    alpha, grey, [](const Eigen::Vector3d&) { return Eigen::Vector3d::Zero().eval(); }, Eigen::Vector3d(0, 0, 19),
    Eigen::Vector3d(0, 0, -1), 39.0, 1.0);
  EXPECT_NEAR(plain[0], tissue[0], 0.015);
  EXPECT_NEAR(plain[2], tissue[2], 0.015);
  CompareWithBaseline(picture, "uniform_slab_emitting_layer");
}

TEST(GlowMapper, ShadesWithAmbientLightAndGlowAsTheBruteForceLaoPredicts)
{
  // (AL + AE) c checked against LaoReference, which shares no code with the fast LAO, the
  // upload or the shader: AL and AE at each sample of the ray through the centre (voxel
  // centres, so no interpolation), composited as the shader's rule says.
  Scene scene = EmittingSlab();
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) { m->SetLaoEmissionGrid(1); };
  const Eigen::Vector3d seen = Render(scene).AtWorld(Eigen::Vector3d::Zero(), 2);

  LaoSettings lao; // as Render sets the mapper
  lao.rays = 16;
  lao.radiusMm = 8.0;
  lao.steps = 16;
  const RayDirections rays = FibonacciDirections(lao.rays);
  const Volume tau = ExtinctionField(scene.t1, scene.tf);
  const Volume ce = ComputeEmission(*scene.activity, scene.emissionTf, scene.fmriToT1, scene.t1.GetGeometry());
  const auto shaded = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3i voxel =
      (scene.t1.GetGeometry().WorldToIndex() * x.homogeneous()).head<3>().array().round().cast<int>();
    const double al = AmbientLightAt(tau, lao, rays, voxel);
    const Eigen::Vector3d ae = AmbientEmissionAt(tau, ce, lao, rays, voxel);
    return Eigen::Vector3d((Eigen::Vector3d::Constant(al) + ae) * 0.6);
  };
  const Eigen::Vector3d expected = CompositeRay([](const Eigen::Vector3d&) { return 0.05; }, shaded, SlabEmission,
    Eigen::Vector3d(0, 0, 19), Eigen::Vector3d(0, 0, -1), 39.0, 1.0);
  ExpectPixel(seen, expected, "LAO with AE");
  // The check has teeth: without LAO (c unlit) the same ray is far from it.
  const Eigen::Vector3d unlit = CompositeRay([](const Eigen::Vector3d&) { return 0.05; },
    [](const Eigen::Vector3d&) { return Eigen::Vector3d(0.6, 0.6, 0.6); }, SlabEmission, Eigen::Vector3d(0, 0, 19),
    Eigen::Vector3d(0, 0, -1), 39.0, 1.0);
  EXPECT_GT((unlit - expected).cwiseAbs().maxCoeff(), 0.05) << "AL and AE must change the pixel";
}

TEST(GlowMapper, VisibilityEnhancementThinsTheTissueByTheFormula)
{
  // alpha' = alpha clamp(e / e_thr, alpha_min, 1) inside the fMRI field of view (the box of
  // its voxel centres, here the emitting layer): e = 0.1 per mm, e_thr 1 leaves a tenth of alpha.
  Scene scene = EmittingSlab();
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) {
    m->AmbientOcclusionOff();
    m->VisibilityEnhancementOn();
    m->SetAlphaMin(0.02);
    m->SetEmissionThreshold(1.0);
  };
  const Eigen::Vector3d seen = Render(scene).AtWorld(Eigen::Vector3d::Zero(), 2);
  const auto alpha = [](const Eigen::Vector3d& x) {
    return std::abs(x[2]) <= 5.5 ? 0.05 * std::clamp(0.1 / 1.0, 0.02, 1.0) : 0.05;
  };
  const auto grey = [](const Eigen::Vector3d&) { return Eigen::Vector3d(0.6, 0.6, 0.6); };
  const Eigen::Vector3d expected =
    CompositeRay(alpha, grey, SlabEmission, Eigen::Vector3d(0, 0, 19), Eigen::Vector3d(0, 0, -1), 39.0, 1.0);
  ExpectPixel(seen, expected, "visibility enhancement");
  const Eigen::Vector3d plain = CompositeRay([](const Eigen::Vector3d&) { return 0.05; }, grey, SlabEmission,
    Eigen::Vector3d(0, 0, 19), Eigen::Vector3d(0, 0, -1), 39.0, 1.0);
  EXPECT_GT((plain - expected).cwiseAbs().maxCoeff(), 0.04) << "the enhancement must change the pixel";
}

TEST(GlowMapper, VisibilityEnhancementRevealsAGlowInsideAnOpaqueShell)
{
  Scene scene;
  scene.t1 = Phantom(CentredGrid(48, 48, 48, 1.0), [](const Eigen::Vector3d& x) {
    const double r = x.norm();
    return r < 14.0 ? 60.0f : (r < 19.0 ? 200.0f : 0.0f);
  });
  scene.tf = Tf({ { 0.0, 0.0, 0.0, 0.0, 0.0 }, { 30.0, 0.5, 0.5, 0.5, 0.0 }, { 60.0, 0.5, 0.5, 0.5, 0.02 },
    { 200.0, 0.8, 0.8, 0.8, 0.9 } });
  scene.activity = Phantom(CentredGrid(18, 18, 18, 3.0),
    [](const Eigen::Vector3d& x) { return static_cast<float>(std::exp(-x.squaredNorm() / (2.0 * 4.0 * 4.0))); });
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) { m->AmbientOcclusionOff(); };
  const Eigen::Vector3d plain = Render(scene).AtWorld(Eigen::Vector3d::Zero(), 2);
  EXPECT_LT(plain[0] - plain[2], 0.03) << "the shell must hide the glow: " << plain.transpose();

  scene.configure = [](vtkNeuroGlowVolumeMapper* m) {
    m->AmbientOcclusionOff();
    m->VisibilityEnhancementOn();
    m->SetAlphaMin(0.02);
    m->SetEmissionThreshold(0.2);
  };
  const Picture enhanced = Render(scene);
  const Eigen::Vector3d seen = enhanced.AtWorld(Eigen::Vector3d::Zero(), 2);
  EXPECT_GT(seen[0] - seen[2], 0.4) << "the glow must show through the shell: " << seen.transpose();
  CompareWithBaseline(enhanced, "shell_visibility_enhancement");
}

TEST(GlowMapper, GlowsOnlyWhereTheTransferFunctionShowsTissue)
{
  // A faint ball of tissue (radius 12 mm) in air, and an activation centred 2 mm outside its
  // surface: its inner half lies in the tissue, its outer half in the air.
  Scene scene;
  scene.t1 =
    Phantom(CentredGrid(48, 48, 48, 1.0), [](const Eigen::Vector3d& x) { return x.norm() < 12.0 ? 100.0f : 0.0f; });
  scene.tf = Tf({ { 0.0, 0.5, 0.5, 0.5, 0.0 }, { 100.0, 0.5, 0.5, 0.5, 0.02 } });
  const Eigen::Vector3d centre(14.0, 0.0, 0.0);
  scene.activity = Phantom(CentredGrid(18, 18, 18, 3.0), [&](const Eigen::Vector3d& x) {
    return static_cast<float>(std::exp(-(x - centre).squaredNorm() / (2.0 * 4.0 * 4.0)));
  });
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) { m->AmbientOcclusionOff(); };
  const Picture kept = Render(scene);
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) {
    m->AmbientOcclusionOff();
    m->GlowOnlyInTissueOff();
  };
  const Picture everywhere = Render(scene);
  auto red = [](const Picture& p, const Eigen::Vector3d& at) {
    const Eigen::Vector3d c = p.AtWorld(at, 1);
    return c[0] - c[2];
  };
  const Eigen::Vector3d inTissue(10.0, 0.0, 0.0), inAir(17.0, 0.0, 0.0);
  EXPECT_GT(red(kept, inTissue), 0.1) << "the activation glows in the tissue: " << red(kept, inTissue);
  EXPECT_LT(red(kept, inAir), 0.01) << "and not in the air";
  EXPECT_GT(red(everywhere, inAir), 0.1) << "switched off, it glows in the air too";
  EXPECT_GT(red(everywhere, inTissue), red(kept, inTissue) - 0.02) << "the tissue's glow is not dimmed by the switch";
}

TEST(GlowMapper, AmbientOcclusionDarkensACavityAndLeavesAConvexSurfaceLit)
{
  // A solid block (top face z = 0) with a narrow pit (radius 2.5 mm, 16 mm deep) at x = -14
  // and a hemispherical bump (radius 6 mm) at x = +14, seen from above; LAO radius 16 mm.
  const Eigen::Vector3d pit(-14.0, 0.0, 0.0), bump(14.0, 0.0, 0.0);
  Scene scene;
  scene.t1 = Phantom(CentredGrid(64, 40, 40, 1.0), [&](const Eigen::Vector3d& x) {
    const bool inPit = (x - pit).head<2>().norm() < 2.5 && x[2] > -16.0;
    const bool solid = (x[2] < 0.0 && !inPit) || (x - bump).norm() < 6.0;
    return solid ? 200.0f : 0.0f;
  });
  scene.tf = Tf({ { 0.0, 0.8, 0.8, 0.8, 0.0 }, { 100.0, 0.8, 0.8, 0.8, 0.0 }, { 200.0, 0.8, 0.8, 0.8, 0.8 } });
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) { m->AmbientOcclusionOff(); };
  const Picture flatLit = Render(scene);
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) {
    m->SetLaoRays(32);
    m->SetLaoRadiusMm(16.0);
    m->SetLaoSteps(31);
  };
  const Picture occluded = Render(scene);

  const Eigen::Vector3d flat(0.0, -12.0, 0.0);
  auto ratio = [&](const Eigen::Vector3d& at) { return occluded.AtWorld(at, 1)[1] / flatLit.AtWorld(at, 1)[1]; };
  const double pitBottom = ratio(pit), plane = ratio(flat), top = ratio(bump + Eigen::Vector3d(0, 0, 6));
  EXPECT_GT(flatLit.AtWorld(pit, 1)[1], 0.5) << "without LAO the pit bottom is as bright as the rest";
  EXPECT_LT(pitBottom, 0.6 * plane) << "pit " << pitBottom << ", plane " << plane;
  // The convex top is not darkened: as lit as the open plane (its upper half-space is free
  // too), and far more than the pit.
  EXPECT_GT(top, 0.95 * plane) << "bump top " << top << ", plane " << plane;
  EXPECT_GT(top, 2.0 * pitBottom);
  // A flat surface keeps about the upper half of its rays (less: its own voxels absorb some).
  EXPECT_GT(plane, 0.1);
  EXPECT_LT(plane, 0.6);
  EXPECT_EQ(occluded.ambientLightComputations, 1);
  CompareWithBaseline(occluded, "cavity_and_bump_lao");
}

TEST(GlowMapper, ActivityOnAnObliqueGridLandsOnTheRightAnatomy)
{
  Scene scene;
  scene.t1 = Phantom(CentredGrid(60, 60, 60, 1.0), [](const Eigen::Vector3d&) { return 50.0f; });
  scene.tf = Tf({ { 0.0, 0.3, 0.3, 0.3, 0.01 }, { 100.0, 0.3, 0.3, 0.3, 0.01 } });
  // An oblique fMRI grid (turned 30 deg about z, then 20 deg about x) with a hot spot at
  // one voxel, and an fMRI->T1 matrix that turns and shifts it again.
  Geometry fmri = CentredGrid(16, 16, 16, 3.0);
  fmri.direction =
    (Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
  const Eigen::Vector3d centre = fmri.IndexToWorld(Eigen::Vector3d(7.5, 7.5, 7.5));
  for (int a = 0; a < 3; ++a)
  {
    fmri.origin[a] -= centre[a]; // grid centre on the world origin
  }
  const Eigen::Vector3d hotIndex(10.0, 5.0, 7.0);
  const Eigen::Vector3d hotFmri = fmri.IndexToWorld(hotIndex);
  Volume activity(fmri);
  for (int k = 0; k < 16; ++k)
  {
    for (int j = 0; j < 16; ++j)
    {
      for (int i = 0; i < 16; ++i)
      {
        activity.At(i, j, k) = static_cast<float>(std::exp(-(Eigen::Vector3d(i, j, k) - hotIndex).squaredNorm() / 1.2));
      }
    }
  }
  scene.activity = activity;
  scene.fmriToT1.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.17, Eigen::Vector3d::UnitY()).toRotationMatrix();
  scene.fmriToT1.topRightCorner<3, 1>() = Eigen::Vector3d(3.0, -2.0, 4.0);
  const Eigen::Vector3d hotT1 = (scene.fmriToT1 * hotFmri.homogeneous()).head<3>();
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) { m->AmbientOcclusionOff(); };
  scene.width = scene.height = 200;

  const Picture top = Render(scene);
  const double mmPerPixel = 2.0 * 0.55 * 59.0 / 200.0;
  const Eigen::Vector2d expected = top.Project(hotT1);
  const Eigen::Vector2d found = top.GlowCentroid();
  EXPECT_LT((found - expected).norm() * mmPerPixel, 1.5)
    << "glow at pixel " << found.transpose() << ", the hot spot projects to " << expected.transpose();
  // Hot spot in the fMRI world without the matrix: that would be several mm away.
  EXPECT_GT((top.Project(hotFmri) - expected).norm() * mmPerPixel, 3.0);

  scene.viewDirection = Eigen::Vector3d(-1.0, 0.0, 0.0); // from the right: shows z
  scene.viewUp = Eigen::Vector3d(0.0, 0.0, 1.0);
  const Picture side = Render(scene);
  EXPECT_LT((side.GlowCentroid() - side.Project(hotT1)).norm() * mmPerPixel, 1.5);
  CompareWithBaseline(top, "oblique_activity_top");
}

TEST(GlowMapper, ContextOnlyClipOpensTheAnatomyAndLeavesTheGlowWhole)
{
  Scene scene;
  scene.t1 =
    Phantom(CentredGrid(48, 48, 48, 1.0), [](const Eigen::Vector3d& x) { return x.norm() < 18.0 ? 200.0f : 0.0f; });
  scene.tf = Tf({ { 0.0, 0.6, 0.6, 0.6, 0.0 }, { 100.0, 0.6, 0.6, 0.6, 0.0 }, { 200.0, 0.6, 0.6, 0.6, 0.9 } });
  scene.activity = Phantom(CentredGrid(18, 18, 18, 3.0),
    [](const Eigen::Vector3d& x) { return static_cast<float>(std::exp(-x.squaredNorm() / (2.0 * 3.0 * 3.0))); });
  const auto clipTop = [](bool signal) {
    return [signal](vtkNeuroGlowVolumeMapper* m) {
      m->AmbientOcclusionOff();
      m->AddGlowClipPlane(0.0, 0.0, -1.0, 0.0); // keeps z <= 0
      m->SetClipSignal(signal);
    };
  };
  // The glow alone (transparent anatomy, so the glow is not kept to tissue), for scale.
  Scene alone = scene;
  alone.tf = Tf({ { 0.0, 0.6, 0.6, 0.6, 0.0 }, { 200.0, 0.6, 0.6, 0.6, 0.0 } });
  alone.configure = [](vtkNeuroGlowVolumeMapper* m) {
    m->AmbientOcclusionOff();
    m->GlowOnlyInTissueOff();
  };
  const double whole = Render(alone).TotalGlow();
  ASSERT_GT(whole, 50.0);

  // From above: the closed sphere hides the glow, the cut opens it.
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) { m->AmbientOcclusionOff(); };
  const double closed = Render(scene).TotalGlow();
  scene.configure = clipTop(false);
  const Picture contextOnly = Render(scene);
  const double opened = contextOnly.TotalGlow();
  EXPECT_LT(closed, 0.02 * whole) << "the closed sphere hides the glow";
  EXPECT_GT(opened, 0.35 * whole) << "opened " << opened << " of " << whole;
  const Eigen::Vector3d cutFace = contextOnly.AtWorld(Eigen::Vector3d(-12.0, 0.0, 0.0), 1);
  EXPECT_GT(cutFace[1], 0.3) << "the cut face of the anatomy is visible beside the glow";

  // From the side: above the cut (z > 0) the glow is as whole as alone when only the
  // anatomy is cut, and gone when the signal is cut too.
  auto sideView = [](Scene s) {
    s.viewDirection = Eigen::Vector3d(-1.0, 0.0, 0.0);
    s.viewUp = Eigen::Vector3d(0.0, 0.0, 1.0);
    return Render(s);
  };
  auto glowAboveCut = [](const Picture& p) {
    const int cutRow = static_cast<int>(std::ceil(p.Project(Eigen::Vector3d::Zero())[1])) + 1;
    double sum = 0.0;
    for (int y = cutRow; y < p.height; ++y)
    {
      for (int x = 0; x < p.width; ++x)
      {
        const auto* q = static_cast<unsigned char*>(p.pixels->GetScalarPointer(x, y, 0));
        sum += std::max(0.0, (q[0] - q[2]) / 255.0);
      }
    }
    return sum;
  };
  const double aloneAbove = glowAboveCut(sideView(alone));
  ASSERT_GT(aloneAbove, 10.0);
  const double contextAbove = glowAboveCut(sideView(scene));
  scene.configure = clipTop(true);
  const double bothAbove = glowAboveCut(sideView(scene));
  EXPECT_NEAR(contextAbove / aloneAbove, 1.0, 0.1) << "context only: the glow above the cut stays whole";
  EXPECT_LT(bothAbove, 0.05 * aloneAbove) << "anatomy and signal: the glow above the cut is gone";
  CompareWithBaseline(contextOnly, "sphere_context_clip");
}

TEST(GlowMapper, ColinGlowSitsOverThePrecentralGyrus)
{
  const std::string t1Path = neuroglow::testing::DataFile("ch2bet.nii.gz"),
                    atlasPath = neuroglow::testing::DataFile("aal.nii.gz");
  NEUROGLOW_REQUIRE_DATA(t1Path);
  NEUROGLOW_REQUIRE_DATA(atlasPath);
  Scene scene;
  scene.t1 = ReadNiftiVolume(t1Path);
  scene.tf = TransferFunction::ReadPreset(std::string(NEUROGLOW_SOURCE_DIR) + "/Resources/Presets/T1Brain.json");
  scene.emissionTf =
    TransferFunction::ReadPreset(std::string(NEUROGLOW_SOURCE_DIR) + "/Resources/Presets/EmissionRamp.json");
  const Volume atlas = ReadNiftiVolume(atlasPath);
  const auto precentral = ResolveLabels("Precentral_L,Precentral_R", atlasPath, LabelsPresent(atlas));
  scene.activity = LabelMask(atlas, precentral); // the activation on the atlas's 2 mm grid, MNI space as the T1
  scene.width = 300;
  scene.height = 300;
  scene.halfHeightMm = 110.0;
  scene.shade = true;
  scene.configure = [](vtkNeuroGlowVolumeMapper* m) {
    m->SetLaoRays(32);
    m->SetLaoRadiusMm(16.0);
    m->SetLaoSteps(31);
    m->SetLaoEmissionGrid(1); // the baseline is the exact AE on the T1 grid (the view's default is 2 mm)
  };
  const Picture glowing = Render(scene);
  Scene quiet = scene;
  quiet.activity.reset();
  const Picture anatomy = Render(quiet);

  // World centroids of the left and right precentral gyri, and of a region far from them.
  auto centroid = [&](const std::string& labels) {
    const Volume mask = LabelMask(atlas, ResolveLabels(labels, atlasPath, LabelsPresent(atlas)));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double n = 0.0;
    const Geometry& g = mask.GetGeometry();
    for (int k = 0; k < g.dims[2]; ++k)
      for (int j = 0; j < g.dims[1]; ++j)
        for (int i = 0; i < g.dims[0]; ++i)
          if (mask.At(i, j, k) > 0.5f)
          {
            sum += g.IndexToWorld(Eigen::Vector3d(i, j, k));
            n += 1.0;
          }
    return Eigen::Vector3d(sum / n);
  };
  for (const std::string side : { "Precentral_L", "Precentral_R" })
  {
    const Eigen::Vector3d c = centroid(side);
    const Eigen::Vector3d with = glowing.AtWorld(c, 1), without = anatomy.AtWorld(c, 1);
    EXPECT_GT((with - without).sum(), 0.3)
      << side << " at " << c.transpose() << ": " << with.transpose() << " vs " << without.transpose();
    EXPECT_GT(with[0], 0.8) << side << " glows";
    EXPECT_GT(without.sum(), 0.3) << side << ": there is brain under the glow";
  }
  const Eigen::Vector3d occipital = centroid("Occipital_Sup_L");
  EXPECT_LT((glowing.AtWorld(occipital, 1) - anatomy.AtWorld(occipital, 1)).cwiseAbs().sum(), 0.06)
    << "the occipital lobe does not glow";
  CompareWithBaseline(glowing, "colin27_precentral_glow");
}

namespace
{
/// Renders one mapper (kept across frames, as in an application) in the shared window, lit
/// by a worker of its own that records what it is told.
struct LiveScene
{
  vtkNew<vtkNeuroGlowVolumeMapper> mapper;
  vtkNew<vtkVolume> volume;
  vtkNew<vtkVolumeProperty> property;
  vtkRenderer* renderer = nullptr;
  vtkRenderWindow* window = nullptr;
  std::shared_ptr<GlowLightingWorker> lighting = GlowLightingWorker::Start();
  std::mutex toldMutex;
  std::vector<std::string> problems;
  std::vector<std::pair<long, double>> displayed; // map, frame done - uploaded (s)

  LiveScene(const Volume& t1, const TransferFunction& tf)
  {
    GlowLightingWorker::Observer told;
    told.problem = [this](const std::string& p) {
      std::lock_guard<std::mutex> lock(this->toldMutex);
      this->problems.push_back(p);
    };
    told.displayed = [this](long map, GlowFeedback::Clock::time_point uploaded, GlowFeedback::Clock::time_point done) {
      std::lock_guard<std::mutex> lock(this->toldMutex);
      this->displayed.emplace_back(map, std::chrono::duration<double>(done - uploaded).count());
    };
    this->lighting->SetObserver(told);
    this->lighting->SetAnatomy(std::make_shared<const Volume>(t1));
    this->property->SetColor(tf.GetColorFunction());
    this->property->SetScalarOpacity(tf.GetOpacityFunction());
    this->mapper->SetInputData(ToImageData(t1, "T1"));
    this->mapper->SetLaoRays(8);
    this->mapper->SetLaoRadiusMm(6.0);
    this->mapper->SetLaoSteps(8);
    this->mapper->SetLight(this->lighting->Current());
    this->volume->SetMapper(this->mapper);
    this->volume->SetProperty(this->property);
    this->window = SharedWindow(this->renderer);
    this->renderer->RemoveAllViewProps();
    this->renderer->AddVolume(this->volume);
    this->window->SetSize(64, 64);
    this->renderer->ResetCamera();
  }
  ~LiveScene()
  {
    this->lighting->SetObserver({});
    this->renderer->RemoveAllViewProps();
  }
  /// A frame as the view draws it now (it says what it draws with).
  void Render() { this->window->Render(); }
  /// Waits for the lighting to finish what the last frame asked for, then draws it.
  void RenderLit()
  {
    this->Render();
    EXPECT_TRUE(this->lighting->WaitUntilIdle(60.0));
    this->mapper->SetLight(this->lighting->Current());
    this->Render();
  }
  int AmbientLightComputations() const { return this->lighting->Current()->ambientLightComputations; }
  /// The green of the picture's centre pixel (0..255).
  int CentreGreen()
  {
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(this->window);
    grab->ReadFrontBufferOff();
    grab->Update();
    return static_cast<unsigned char*>(grab->GetOutput()->GetScalarPointer(32, 32, 0))[1];
  }
};

Volume Ball()
{
  return Phantom(CentredGrid(24, 24, 24, 1.0), [](const Eigen::Vector3d& x) { return x.norm() < 8.0 ? 200.0f : 0.0f; });
}
TransferFunction BallTf()
{
  return Tf({ { 0.0, 0.5, 0.5, 0.5, 0.0 }, { 200.0, 0.9, 0.9, 0.9, 0.8 } });
}
} // namespace

TEST(GlowMapper, RecomputesAmbientLightOnlyWhenTheOpacityChanges)
{
  LiveScene live(Ball(), BallTf());
  live.RenderLit();
  live.RenderLit();
  EXPECT_EQ(live.AmbientLightComputations(), 1) << "a second frame reuses AL";
  live.property->GetRGBTransferFunction(0)->AddRGBPoint(100.0, 1.0, 0.0, 0.0);
  live.RenderLit();
  EXPECT_EQ(live.AmbientLightComputations(), 1) << "a colour-only change keeps AL";
  live.property->GetScalarOpacity(0)->AddPoint(100.0, 0.5);
  live.RenderLit();
  EXPECT_EQ(live.AmbientLightComputations(), 2) << "an opacity change recomputes AL";
  live.mapper->AmbientOcclusionOff();
  live.property->GetScalarOpacity(0)->AddPoint(150.0, 0.7);
  live.RenderLit();
  EXPECT_EQ(live.AmbientLightComputations(), 2) << "with LAO off nothing is computed";
  EXPECT_EQ(live.lighting->Current()->ambientLight, nullptr) << "nor kept";
}

TEST(GlowMapper, DrawsAtOnceAndTheFinishedLightingWhenItArrives)
{
  LiveScene live(Ball(), BallTf());
  live.Render();
  EXPECT_EQ(live.mapper->GetLight()->ambientLight, nullptr) << "the first frame comes before any lighting";
  const int unlit = live.CentreGreen();
  EXPECT_GT(unlit, 50) << "and shows the anatomy (constant ambient)";
  live.RenderLit();
  ASSERT_NE(live.mapper->GetLight()->ambientLight, nullptr);
  EXPECT_NE(live.CentreGreen(), unlit) << "the finished AL changes the shading";
}

TEST(GlowMapper, TellsTheLightingOwnerWhenEachMapIsFirstShown)
{
  LiveScene live(Ball(), BallTf());
  const TransferFunction emission = OrangeEmission();
  live.mapper->SetEmissionColor(emission.GetColorFunction());
  live.mapper->SetEmissionOpacity(emission.GetOpacityFunction());
  const Volume map =
    Phantom(CentredGrid(8, 8, 8, 3.0), [](const Eigen::Vector3d& x) { return x.norm() < 4.0 ? 1.0f : 0.0f; });
  live.lighting->SetActivity(std::make_shared<const Volume>(map), Eigen::Matrix4d::Identity(), 7);
  live.RenderLit();
  live.Render();
  live.lighting->SetActivity(std::make_shared<const Volume>(map), Eigen::Matrix4d::Identity(), 8);
  live.RenderLit();
  std::lock_guard<std::mutex> lock(live.toldMutex);
  ASSERT_EQ(live.displayed.size(), 2u) << "once per map, not once per frame";
  EXPECT_EQ(live.displayed[0].first, 7);
  EXPECT_EQ(live.displayed[1].first, 8);
  for (const auto& d : live.displayed)
  {
    EXPECT_GE(d.second, 0.0) << "the frame is done after the upload";
  }
}

TEST(GlowMapper, RefusesLightingComputedForAnotherT1AndStillDrawsTheAnatomy)
{
  LiveScene live(Ball(), BallTf());
  live.RenderLit();
  auto other = std::make_shared<GlowLight>(*live.lighting->Current());
  other->ambientLight = std::make_shared<const Volume>(Volume(CentredGrid(12, 12, 12, 2.0)));
  std::vector<std::string> messages;
  vtkNew<vtkCallbackCommand> onError;
  onError->SetClientData(&messages);
  onError->SetCallback([](vtkObject*, unsigned long, void* clientData, void* callData) {
    static_cast<std::vector<std::string>*>(clientData)->push_back(static_cast<const char*>(callData));
  });
  live.mapper->AddObserver(vtkCommand::ErrorEvent, onError);
  live.mapper->SetLight(other);
  live.Render();
  live.Render();
  ASSERT_EQ(messages.size(), 1u) << "one report, not one per frame";
  EXPECT_NE(messages[0].find("another T1 grid"), std::string::npos) << messages[0];
  EXPECT_GT(live.CentreGreen(), 50) << "the anatomy is drawn all the same";
}

TEST(GlowMapper, AnUnusableActivityMapIsReportedOnceAndTheAnatomyStillDrawn)
{
  LiveScene live(Ball(), BallTf());
  Volume rgb(CentredGrid(8, 8, 8, 3.0), 3); // three components: not an activity map
  const TransferFunction emission = OrangeEmission();
  live.mapper->SetEmissionColor(emission.GetColorFunction());
  live.mapper->SetEmissionOpacity(emission.GetOpacityFunction());
  live.lighting->SetActivity(std::make_shared<const Volume>(rgb), Eigen::Matrix4d::Identity(), 1);
  live.RenderLit();
  live.RenderLit();
  {
    std::lock_guard<std::mutex> lock(live.toldMutex);
    ASSERT_EQ(live.problems.size(), 1u) << "one report, not one per frame";
    EXPECT_NE(live.problems[0].find("activity map must be a non-empty scalar volume"), std::string::npos)
      << live.problems[0];
  }
  EXPECT_EQ(live.mapper->GetLight()->emission, nullptr) << "nothing glows";
  EXPECT_GT(live.CentreGreen(), 50) << "the anatomy is drawn all the same";
}
