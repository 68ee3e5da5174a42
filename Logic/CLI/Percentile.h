#pragma once
// The p-quantile (0..1, nearest rank) of timings the commands print; 0 for none.

#include <algorithm>
#include <vector>

namespace neuroglow::cli
{

inline double Percentile(std::vector<double> v, double p)
{
  if (v.empty())
  {
    return 0.0;
  }
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * (v.size() - 1) + 0.5)];
}

} // namespace neuroglow::cli
