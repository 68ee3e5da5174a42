#include "StoredType.h"

#include <cmath>

namespace neuroglow
{

bool IsStorableType(const std::string& type)
{
  return type == "float32" || type == "uint8" || type == "int16" || type == "uint16";
}

bool FitsStoredType(const Volume& volume, const std::string& type)
{
  if (type == "float32")
  {
    return true;
  }
  double low = 0.0, high = 0.0;
  if (type == "uint8")
  {
    high = 255.0;
  }
  else if (type == "int16")
  {
    low = -32768.0;
    high = 32767.0;
  }
  else if (type == "uint16")
  {
    high = 65535.0;
  }
  else
  {
    return false;
  }
  for (const float v : volume.Data())
  {
    if (!(v >= low && v <= high) || v != std::nearbyint(v))
    {
      return false;
    }
  }
  return true;
}

} // namespace neuroglow
