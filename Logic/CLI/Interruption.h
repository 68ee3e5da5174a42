#pragma once
// Ctrl-C and SIGTERM for the long-running commands (receive, session): the first one asks
// the command to stop cleanly (the source stopped, what it held recorded, the exports
// written) instead of killing it mid-write.

namespace neuroglow::cli
{

/// Installs the handlers for SIGINT and SIGTERM.
void CatchInterruptions();
/// True once SIGINT or SIGTERM has arrived.
bool Interrupted();

} // namespace neuroglow::cli
