#pragma once
// Text files for transforms (docs/conventions.md, RAS world mm):
//  - a 4x4 matrix file: 4 lines of 4 numbers (e.g. fmri_to_t1.txt);
//  - motion.tsv: header `volume m00 m01 m02 m03 m10 ... m23`, one row per volume with the
//    12 numbers of the 3x4 matrix that maps a point of volume 0's world to the same tissue
//    point in that volume's world.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace neuroglow
{

void WriteMatrixFile(const std::string& path, const Eigen::Matrix4d& m);
/// Throws InputError when the file is missing or is not 4 lines of 4 finite numbers.
Eigen::Matrix4d ReadMatrixFile(const std::string& path);

void WriteMotionTsv(const std::string& path, const std::vector<Eigen::Matrix4d>& motion);
/// Rows in file order; throws InputError on a malformed header or row.
std::vector<Eigen::Matrix4d> ReadMotionTsv(const std::string& path);

} // namespace neuroglow
