#include "ParallelBackend.h"

#include <vtkSMPTools.h>

#include <cstdlib>

namespace neuroglow
{

void EnableParallelBackend()
{
  if (std::getenv("VTK_SMP_BACKEND_IN_USE") == nullptr)
  {
    vtkSMPTools::SetBackend("STDThread");
  }
}

} // namespace neuroglow
