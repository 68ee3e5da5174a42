#pragma once
// Measures of head motion from rigid world transforms (RAS mm, docs/conventions.md):
// parameters for FSL's .par files, framewise displacement (Power et al. 2012) and the RMS
// deviation between two transforms over a sphere (Jenkinson 1999, as FSL's rmsdiff).

#include "RigidTransform.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace neuroglow
{

/// Inverse of RigidMatrix(p, centre): rotations rx, ry, rz (radians, R = Rz Ry Rx) and the
/// translation of the centre (mm). Assumes `m` is rigid (orthonormal rotation block).
RigidParameters ParametersFromMatrix(const Eigen::Matrix4d& m, const Eigen::Vector3d& centreMm);

/// Power's FD between consecutive parameter sets: sum of |d translation| (mm) plus
/// `radiusMm` times the sum of |d rotation| (radians): the arc on a sphere of 50 mm.
double FramewiseDisplacement(const RigidParameters& previous, const RigidParameters& current, double radiusMm = 50.0);

/// RMS displacement (mm) of M = a * b^-1 - I over a solid sphere of `radiusMm` about
/// `centreMm`: sqrt(R^2/5 tr(A^T A) + |A c + t|^2), A and t the blocks of M (Jenkinson 1999,
/// FSL rmsdiff). Zero when a == b.
double RmsDeviation(
  const Eigen::Matrix4d& a, const Eigen::Matrix4d& b, const Eigen::Vector3d& centreMm, double radiusMm = 50.0);

/// FSL .par: one line per volume, "rx ry rz tx ty tz" (radians, mm), two spaces apart.
void WriteParFile(const std::string& path, const std::vector<RigidParameters>& parameters);

/// A two-column TSV (header `volume <name>`), one row per value. Throws InputError when the
/// file cannot be written.
void WriteColumnTsv(const std::string& path, const std::string& name, const std::vector<double>& values);

} // namespace neuroglow
