#include "TransformFiles.h"

#include "InputError.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace neuroglow
{
namespace
{
std::ofstream OpenForWriting(const std::string& path)
{
  std::ofstream out(path);
  if (!out)
  {
    throw InputError(path + ": cannot open for writing");
  }
  out << std::setprecision(10);
  return out;
}

void Close(std::ofstream& out, const std::string& path)
{
  out.close();
  if (!out)
  {
    throw InputError(path + ": write failed");
  }
}
} // namespace

void WriteMatrixFile(const std::string& path, const Eigen::Matrix4d& m)
{
  std::ofstream out = OpenForWriting(path);
  for (int r = 0; r < 4; ++r)
  {
    out << m(r, 0) << ' ' << m(r, 1) << ' ' << m(r, 2) << ' ' << m(r, 3) << '\n';
  }
  Close(out, path);
}

Eigen::Matrix4d ReadMatrixFile(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
  {
    throw InputError(path + ": no such file or not readable");
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      if (!(in >> m(r, c)) || !std::isfinite(m(r, c)))
      {
        throw InputError(path + ": not a 4x4 matrix (4 lines of 4 numbers)");
      }
    }
  }
  std::string rest;
  if (in >> rest)
  {
    throw InputError(path + ": more than 16 numbers; not a 4x4 matrix");
  }
  return m;
}

void WriteMotionTsv(const std::string& path, const std::vector<Eigen::Matrix4d>& motion)
{
  std::ofstream out = OpenForWriting(path);
  out << "volume";
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      out << "\tm" << r << c;
    }
  }
  out << '\n';
  for (std::size_t v = 0; v < motion.size(); ++v)
  {
    out << v;
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 4; ++c)
      {
        out << '\t' << motion[v](r, c);
      }
    }
    out << '\n';
  }
  Close(out, path);
}

std::vector<Eigen::Matrix4d> ReadMotionTsv(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
  {
    throw InputError(path + ": no such file or not readable");
  }
  std::string line;
  if (!std::getline(in, line) || line.rfind("volume", 0) != 0)
  {
    throw InputError(path + ": not a motion.tsv (header must start with 'volume m00 ...')");
  }
  std::vector<Eigen::Matrix4d> motion;
  int lineNumber = 1;
  while (std::getline(in, line))
  {
    ++lineNumber;
    if (line.empty())
    {
      continue;
    }
    std::istringstream row(line);
    double volume;
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    bool ok = static_cast<bool>(row >> volume);
    for (int r = 0; r < 3 && ok; ++r)
    {
      for (int c = 0; c < 4 && ok; ++c)
      {
        ok = static_cast<bool>(row >> m(r, c)) && std::isfinite(m(r, c));
      }
    }
    if (!ok)
    {
      throw InputError(path + ": line " + std::to_string(lineNumber) + " is not 13 numbers");
    }
    motion.push_back(m);
  }
  return motion;
}

} // namespace neuroglow
