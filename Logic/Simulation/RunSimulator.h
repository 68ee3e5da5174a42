#pragma once
// A realistic task-fMRI run made from a real T1 and a label atlas, with its ground truth.
//
// Per acquisition a (t = a * TR): the EPI grid (axial, `matrix` voxels of `voxelMm`, placed
// over the head with its slab centred on the active labels) is mapped into T1 world through
// the head pose of that volume and the fMRI->T1 offset; each EPI voxel averages
// `subsamples`^3 points of the high-resolution EPI-contrast image across its footprint (so
// motion changes partial volume as it does in a scanner). BOLD = the design's response
// (every condition +1, HRF-convolved), amplitude CNR * sigma, in the fraction of the voxel
// covered by the labels; the amplitude is the sustained plateau (1) for the block shortcut,
// and the response's peak over the run for other designs (short events never reach the
// plateau: CNR is then the largest signal change over the noise). Noise: AR(1) with coefficient `ar` and marginal sigma
// = mean brain signal / SNR (white thermal noise when ar = 0); a linear drift of `driftPerMinute` of the signal;
// optional spikes (one slice brightened) and dropped volumes (not in the output).

#include "TaskDesign.h"
#include "RigidTransform.h"
#include "TissueContrast.h"
#include "Volume.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace neuroglow
{

struct SimulationSettings
{
  int volumes = 120; // acquisitions, dropped ones included
  double trS = 2.0;
  TaskDesign design; // default blocks: period 40 s, 20 s task first
  std::array<int, 3> matrix{ 64, 64, 22 };
  std::array<double, 3> voxelMm{ 3.75, 3.75, 3.75 };
  double cnr = 1.0;             // BOLD amplitude / noise sigma (see below)
  double snr = 100.0;           // mean brain signal / noise sigma
  double motionMm = 1.5;        // peak translation magnitude, mm
  double motionDeg = 1.5;       // peak rotation per axis, degrees
  double driftPerMinute = 0.01; // fractional signal change per minute
  double ar = 0.3;              // AR(1) coefficient of the noise
  std::uint64_t seed = 1;
  RigidParameters fmriOffset; // fMRI world -> T1 world, about the grid centre
  int spikes = 0;
  int dropped = 0;
  int subsamples = 3; // per axis, across each EPI voxel
};

struct SimulatedRun
{
  VolumeSeries run;                    // the volumes written (dropped ones left out)
  std::vector<int> acquisition;        // acquisition index of each written volume
  std::vector<Eigen::Matrix4d> motion; // per written volume: volume-0 world -> its world
  Volume activation;                   // active fraction per EPI voxel (volume 0's pose)
  Eigen::Matrix4d fmriToT1 = Eigen::Matrix4d::Identity();
  std::vector<int> droppedAcquisitions;
  std::vector<std::array<int, 2>> spikes; // (acquisition, slice)
  double noiseSigma = 0.0;
  double meanBrainSignal = 0.0;
};

class RunSimulator
{
public:
  /// `activeMask` is 1 inside the activated labels (any grid, placed by its own geometry).
  /// Validates the settings (InputError on a bad one) and prepares the EPI contrast image.
  RunSimulator(const Volume& t1, const Volume& activeMask, const SimulationSettings& settings);

  /// Simulates the run. Deterministic: the same inputs and seed give the same voxels.
  /// `progress` gets (done, total) acquisitions.
  SimulatedRun Run(const std::function<void(int, int)>& progress = {}) const;

  /// The EPI grid (fMRI world) the run is acquired on.
  const Geometry& EpiGrid() const { return this->Grid; }
  /// The T1's intensity classes the EPI contrast was made from.
  const TissueClasses& GetTissueClasses() const { return this->Classes; }

private:
  const Volume& ActiveMask;
  SimulationSettings Settings;
  TissueClasses Classes;
  Volume EpiContrast; // on the T1 grid, in [0, 1]
  Geometry Grid;
};

} // namespace neuroglow
