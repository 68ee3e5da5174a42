#include "RunSimulator.h"

#include "MathConstants.h"
#include "InputError.h"
#include "TissueContrast.h"
#include "VolumeImageData.h"

#include <Eigen/LU>
#include <vtkImageData.h>
#include <vtkImageGaussianSmooth.h>
#include <vtkNew.h>
#include <vtkSMPTools.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

namespace neuroglow
{
namespace
{
constexpr double SignalScale = 1000.0; // EPI intensity of CSF
constexpr double SpikeGain = 1.3;      // a spiking slice is 30% brighter

void Require(bool ok, const std::string& what)
{
  if (!ok)
  {
    throw InputError("simulate: " + what);
  }
}

void Validate(const SimulationSettings& s)
{
  Require(s.volumes >= 1 && s.volumes <= 100000, "--volumes must be between 1 and 100000");
  Require(s.trS > 0.0 && std::isfinite(s.trS), "--tr must be a positive number of seconds");
  for (int a = 0; a < 3; ++a)
  {
    Require(s.matrix[a] >= 1 && s.matrix[a] <= 512, "--matrix values must be between 1 and 512");
    Require(s.voxelMm[a] > 0.0 && s.voxelMm[a] <= 50.0, "--voxel must be between 0 and 50 mm");
  }
  Require(s.cnr >= 0.0 && std::isfinite(s.cnr), "--cnr must be >= 0");
  Require(s.snr > 0.0 && std::isfinite(s.snr), "--snr must be > 0");
  Require(s.motionMm >= 0.0 && s.motionMm <= 100.0, "--motion-mm must be between 0 and 100");
  Require(s.motionDeg >= 0.0 && s.motionDeg <= 90.0, "--motion-deg must be between 0 and 90");
  Require(std::isfinite(s.driftPerMinute) && std::abs(s.driftPerMinute) < 1.0, "--drift must lie in (-1, 1)");
  Require(s.ar >= 0.0 && s.ar < 1.0, "--ar must lie in [0, 1)");
  Require(s.spikes >= 0 && s.spikes < s.volumes, "--spikes must be between 0 and volumes - 1");
  Require(
    s.dropped >= 0 && s.dropped < s.volumes - 1, "--drop must leave at least two volumes (between 0 and volumes - 2)");
  Require(s.subsamples >= 1 && s.subsamples <= 8, "subsamples must be between 1 and 8");
  for (int a = 0; a < 3; ++a)
  {
    Require(std::isfinite(s.fmriOffset.translationMm[a]) && std::isfinite(s.fmriOffset.rotationRad[a]),
      "--fmri-offset must be six finite numbers");
  }
}

// Centre of mass (world mm) of voxels where `weight` > threshold; nullopt-like flag if none.
bool CentreOfMass(const Volume& v, float threshold, Eigen::Vector3d& centre)
{
  const auto& d = v.GetGeometry().dims;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double count = 0.0;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      for (int i = 0; i < d[0]; ++i)
      {
        if (v.At(i, j, k) > threshold)
        {
          sum += Eigen::Vector3d(i, j, k);
          count += 1.0;
        }
      }
    }
  }
  if (count == 0.0)
  {
    return false;
  }
  centre = v.GetGeometry().IndexToWorld(sum / count);
  return true;
}

// One smooth random curve per motion parameter: a sum of three slow sinusoids, zero at t = 0.
struct MotionCurves
{
  std::array<std::array<double, 3>, 6> amplitude{}, period{}, phase{};
  std::array<double, 6> scale{};

  double Raw(int p, double t) const
  {
    double v = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      v += amplitude[p][c] * (std::sin(2 * Pi * t / period[p][c] + phase[p][c]) - std::sin(phase[p][c]));
    }
    return v;
  }

  RigidParameters At(double t) const
  {
    RigidParameters r;
    for (int a = 0; a < 3; ++a)
    {
      r.translationMm[a] = scale[a] * Raw(a, t);
      r.rotationRad[a] = scale[3 + a] * Raw(3 + a, t);
    }
    return r;
  }
};

MotionCurves MakeMotion(const SimulationSettings& s, std::mt19937_64& rng)
{
  MotionCurves m;
  const double runS = s.volumes * s.trS;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int p = 0; p < 6; ++p)
  {
    for (int c = 0; c < 3; ++c)
    {
      m.amplitude[p][c] = 0.5 + 0.5 * unit(rng);
      m.period[p][c] = 30.0 + unit(rng) * std::max(30.0, runS);
      m.phase[p][c] = 2 * Pi * unit(rng);
    }
  }
  // Scale so the peak translation magnitude is motionMm and each rotation peaks at motionDeg.
  double peakTranslation = 0.0;
  std::array<double, 3> peakRotation{};
  for (int a = 0; a < s.volumes; ++a)
  {
    const double t = a * s.trS;
    const Eigen::Vector3d tr(m.Raw(0, t), m.Raw(1, t), m.Raw(2, t));
    peakTranslation = std::max(peakTranslation, tr.norm());
    for (int r = 0; r < 3; ++r)
    {
      peakRotation[r] = std::max(peakRotation[r], std::abs(m.Raw(3 + r, t)));
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    m.scale[a] = peakTranslation > 0.0 ? s.motionMm / peakTranslation : 0.0;
    m.scale[3 + a] = peakRotation[a] > 0.0 ? (s.motionDeg * Pi / 180.0) / peakRotation[a] : 0.0;
  }
  return m;
}

// The EPI point-spread: a Gaussian of FWHM one EPI voxel per axis, applied on the T1 grid
// before the footprint average (together they give EPI's blur).
Volume PointSpreadBlur(const Volume& contrast, const std::array<double, 3>& epiVoxelMm)
{
  vtkNew<vtkImageGaussianSmooth> smooth;
  smooth->SetInputData(ToImageData(contrast, "contrast"));
  double sigma[3], radius[3];
  for (int a = 0; a < 3; ++a)
  {
    sigma[a] = epiVoxelMm[a] / 2.3548 / contrast.GetGeometry().spacing[a]; // in T1 voxels
    radius[a] = 3.0;                                                       // in sigmas
  }
  smooth->SetStandardDeviations(sigma);
  smooth->SetRadiusFactors(radius);
  smooth->SetDimensionality(3);
  smooth->Update();
  return FromImageData(smooth->GetOutput());
}

std::vector<int> PickDistinct(int count, int from, int to, std::mt19937_64& rng)
{
  std::set<int> picked;
  std::uniform_int_distribution<int> pick(from, to);
  while (static_cast<int>(picked.size()) < count)
  {
    picked.insert(pick(rng));
  }
  return { picked.begin(), picked.end() };
}

// Averages the EPI contrast and the active mask over each EPI voxel's footprint.
struct FootprintSampler
{
  const Volume* contrast;
  const Volume* mask;
  Eigen::Matrix4d epiToContrast; // EPI voxel index -> contrast-image voxel index
  Eigen::Matrix4d epiToMask;     // EPI voxel index -> mask voxel index
  int n;
  std::array<int, 3> dims;
  std::vector<float>* base;
  std::vector<float>* fraction;

  void operator()(vtkIdType rowBegin, vtkIdType rowEnd) const
  {
    const Eigen::Matrix3d lc = epiToContrast.topLeftCorner<3, 3>();
    const Eigen::Matrix3d lm = epiToMask.topLeftCorner<3, 3>();
    std::vector<Eigen::Vector3d> offC, offM;
    for (int a = 0; a < n; ++a)
    {
      for (int b = 0; b < n; ++b)
      {
        for (int c = 0; c < n; ++c)
        {
          const Eigen::Vector3d u((a + 0.5) / n - 0.5, (b + 0.5) / n - 0.5, (c + 0.5) / n - 0.5);
          offC.push_back(lc * u);
          offM.push_back(lm * u);
        }
      }
    }
    const double inv = 1.0 / offC.size();
    for (vtkIdType row = rowBegin; row < rowEnd; ++row)
    {
      const int j = static_cast<int>(row % dims[1]);
      const int k = static_cast<int>(row / dims[1]);
      for (int i = 0; i < dims[0]; ++i)
      {
        const Eigen::Vector4d ijk(i, j, k, 1.0);
        const Eigen::Vector3d pc = (epiToContrast * ijk).head<3>();
        const Eigen::Vector3d pm = (epiToMask * ijk).head<3>();
        double b = 0.0, f = 0.0;
        for (std::size_t s = 0; s < offC.size(); ++s)
        {
          b += contrast->SampleIndex(pc + offC[s]);
          f += mask->SampleIndex(pm + offM[s]);
        }
        const std::size_t index =
          static_cast<std::size_t>(i) + static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(row);
        (*base)[index] = static_cast<float>(b * inv);
        (*fraction)[index] = static_cast<float>(f * inv);
      }
    }
  }
};

// Each EPI voxel's footprint averages of the contrast image and of the active mask, for the
// pose of one acquisition.
struct FootprintAverages
{
  std::vector<float> base;     // EPI contrast, in [0, 1]
  std::vector<float> fraction; // covered by the active labels, in [0, 1]
};

void AverageFootprints(const Volume& contrast, const Volume& mask, const Eigen::Matrix4d& epiToT1, int subsamples,
  const std::array<int, 3>& dims, FootprintAverages& averages)
{
  const Eigen::Matrix4d contrastFromWorld = contrast.GetGeometry().WorldToIndex();
  const Eigen::Matrix4d maskFromWorld = mask.GetGeometry().WorldToIndex();
  FootprintSampler sampler{ &contrast, &mask, contrastFromWorld * epiToT1, maskFromWorld * epiToT1, subsamples, dims,
    &averages.base, &averages.fraction };
  vtkSMPTools::For(0, static_cast<vtkIdType>(dims[1]) * dims[2], sampler);
}

// The BOLD amplitude's unit (see the header): the plateau for blocks, else the peak.
double ResponseUnit(const SimulationSettings& s)
{
  if (s.design.IsPeriodic())
  {
    return 1.0;
  }
  double responsePeak = 0.0;
  for (int a = 0; a < s.volumes; ++a)
  {
    responsePeak = std::max(responsePeak, std::abs(s.design.ContrastResponse({}, a * s.trS)));
  }
  return responsePeak > 0.0 ? responsePeak : 1.0; // no event in the run: no BOLD
}

// The dropped acquisitions, then the spikes with their slices, from the events' own stream.
void PlaceDropsAndSpikes(const SimulationSettings& s, int slices, std::mt19937_64& eventRng, SimulatedRun& out)
{
  out.droppedAcquisitions = PickDistinct(s.dropped, 1, s.volumes - 1, eventRng);
  for (int a : PickDistinct(s.spikes, 1, s.volumes - 1, eventRng))
  {
    std::uniform_int_distribution<int> slice(0, slices - 1);
    out.spikes.push_back({ a, slice(eventRng) });
  }
}

// The truth taken from the first acquisition (volume 0's pose): the active fraction per voxel,
// and the mean brain signal that sets the noise sigma through the SNR.
void MeasureFirstVolume(const Geometry& g, const FootprintAverages& averages, double snr, SimulatedRun& out)
{
  out.activation = Volume(g, 1);
  std::copy(averages.fraction.begin(), averages.fraction.end(), out.activation.Data().begin());
  double sum = 0.0, count = 0.0;
  for (float b : averages.base)
  {
    if (b > 0.3f) // brain tissue: contrast 0.55 (white) .. 1 (CSF)
    {
      sum += SignalScale * b;
      count += 1.0;
    }
  }
  Require(count > 0.0, "the EPI slab covers no brain tissue of the T1");
  out.meanBrainSignal = sum / count;
  out.noiseSigma = out.meanBrainSignal / snr;
}

// Per-voxel AR(1) noise of marginal sigma: fresh draws at the first acquisition, then one
// step of the process per acquisition (dropped ones included: the scanner's time goes on).
class Ar1Noise
{
public:
  Ar1Noise(std::size_t voxels, double ar, std::uint64_t seed)
    : Rng(seed)
    , Values(voxels)
    , Ar(ar)
  {
  }

  void Start(double sigma)
  {
    this->Sigma = sigma;
    for (auto& e : this->Values)
    {
      e = static_cast<float>(this->Sigma * this->Gauss(this->Rng));
    }
  }

  void Step()
  {
    const double innovation = std::sqrt(1.0 - this->Ar * this->Ar) * this->Sigma;
    for (auto& e : this->Values)
    {
      e = static_cast<float>(this->Ar * e + innovation * this->Gauss(this->Rng));
    }
  }

  const std::vector<float>& Get() const { return this->Values; }

private:
  std::mt19937_64 Rng;
  std::normal_distribution<double> Gauss{ 0.0, 1.0 };
  std::vector<float> Values;
  double Ar;
  double Sigma = 0.0;
};

// One acquired volume: the drifting baseline, the BOLD in the active fraction, the noise.
Volume ComposeVolume(
  const Geometry& g, const FootprintAverages& averages, const std::vector<float>& noise, double driftGain, double bold)
{
  Volume v(g, 1);
  auto& voxels = v.Data();
  for (std::size_t i = 0; i < voxels.size(); ++i)
  {
    voxels[i] = static_cast<float>(SignalScale * averages.base[i] * driftGain + averages.fraction[i] * bold + noise[i]);
  }
  return v;
}

// Brightens the slices that spike at `acquisition`.
void ApplySpikes(Volume& v, const std::vector<std::array<int, 2>>& spikes, int acquisition)
{
  const auto& dims = v.GetGeometry().dims;
  for (const auto& spike : spikes)
  {
    if (spike[0] != acquisition)
    {
      continue;
    }
    for (int j = 0; j < dims[1]; ++j)
    {
      for (int i = 0; i < dims[0]; ++i)
      {
        v.At(i, j, spike[1]) *= static_cast<float>(SpikeGain);
      }
    }
  }
}
} // namespace

RunSimulator::RunSimulator(const Volume& t1, const Volume& activeMask, const SimulationSettings& settings)
  : ActiveMask(activeMask)
  , Settings(settings)
{
  Validate(settings);
  Require(!t1.Empty() && t1.GetComponents() == 1, "the T1 must be a scalar 3D volume");
  Require(!activeMask.Empty(), "the atlas is empty");
  this->Classes = ClassifyT1(t1);
  this->EpiContrast = PointSpreadBlur(EpiContrastFromT1(t1, this->Classes), settings.voxelMm);

  // Axial EPI slab over the head: in-plane centre at the head's centre of mass, slab centred
  // on the activated labels (as an operator would place it), else on the head.
  Eigen::Vector3d head, labels;
  Require(CentreOfMass(this->EpiContrast, 0.0f, head), "the T1 has no tissue above background");
  Eigen::Vector3d centre = head;
  if (CentreOfMass(activeMask, 0.5f, labels))
  {
    centre.z() = labels.z();
  }
  Geometry& g = this->Grid;
  g.dims = settings.matrix;
  g.spacing = settings.voxelMm;
  g.direction = Eigen::Matrix3d::Identity();
  for (int a = 0; a < 3; ++a)
  {
    g.origin[a] = centre[a] - 0.5 * (g.dims[a] - 1) * g.spacing[a];
  }
}

SimulatedRun RunSimulator::Run(const std::function<void(int, int)>& progress) const
{
  const SimulationSettings& s = this->Settings;
  const Geometry& g = this->Grid;
  const Eigen::Vector3d gridCentre =
    g.IndexToWorld(Eigen::Vector3d(0.5 * (g.dims[0] - 1), 0.5 * (g.dims[1] - 1), 0.5 * (g.dims[2] - 1)));

  SimulatedRun out;
  out.run.geometry = g;
  out.run.trSeconds = s.trS;
  out.fmriToT1 = RigidMatrix(s.fmriOffset, gridCentre);

  // Independent random streams, so e.g. adding spikes does not change the noise.
  std::mt19937_64 motionRng(s.seed * 0x9E3779B97F4A7C15ull + 1);
  std::mt19937_64 eventRng(s.seed * 0x9E3779B97F4A7C15ull + 2);
  Ar1Noise noise(g.VoxelCount(), s.ar, s.seed * 0x9E3779B97F4A7C15ull + 3);
  const MotionCurves motion = MakeMotion(s, motionRng);
  PlaceDropsAndSpikes(s, g.dims[2], eventRng, out);

  FootprintAverages averages{ std::vector<float>(g.VoxelCount()), std::vector<float>(g.VoxelCount()) };
  const Eigen::Matrix4d epiIndexToWorld = g.IndexToWorld();
  const double responseUnit = ResponseUnit(s);
  for (int a = 0; a < s.volumes; ++a)
  {
    const double t = a * s.trS;
    // Volume a's world point p shows the tissue at H^-1 p of volume 0's world (H = motion).
    const Eigen::Matrix4d h = RigidMatrix(motion.At(t), gridCentre);
    const Eigen::Matrix4d epiToT1 = out.fmriToT1 * h.inverse() * epiIndexToWorld;
    AverageFootprints(this->EpiContrast, this->ActiveMask, epiToT1, s.subsamples, g.dims, averages);
    if (a == 0)
    {
      MeasureFirstVolume(g, averages, s.snr, out);
      noise.Start(out.noiseSigma);
    }
    else
    {
      noise.Step();
    }
    // A dropped volume never arrives; the scanner's time and noise go on.
    if (!std::binary_search(out.droppedAcquisitions.begin(), out.droppedAcquisitions.end(), a))
    {
      const double driftGain = 1.0 + s.driftPerMinute * t / 60.0;
      const double bold = s.cnr * out.noiseSigma * s.design.ContrastResponse({}, t) / responseUnit;
      out.run.volumes.push_back(ComposeVolume(g, averages, noise.Get(), driftGain, bold));
      ApplySpikes(out.run.volumes.back(), out.spikes, a);
      out.acquisition.push_back(a);
      out.motion.push_back(h);
    }
    if (progress)
    {
      progress(a + 1, s.volumes);
    }
  }
  return out;
}

} // namespace neuroglow
