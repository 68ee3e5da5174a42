#pragma once
// Mathematical constants the project names once (C++17's standard library has no pi).

namespace neuroglow
{

/// The ratio of a circle's circumference to its diameter (2 Pi radians in a full turn).
inline constexpr double Pi = 3.14159265358979323846;

} // namespace neuroglow
