#pragma once
// ParaView's VTK is built with the Sequential SMP backend as its default and STDThread
// compiled in; vtkSMPTools loops run on one core unless the backend is switched.

namespace neuroglow
{

/// Selects VTK's STDThread SMP backend (all cores) unless VTK_SMP_BACKEND_IN_USE chose one.
/// Safe to call more than once.
void EnableParallelBackend();

} // namespace neuroglow
