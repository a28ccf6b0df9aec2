#pragma once
// SIGINT / SIGTERM as a flag that the per-scan loops read between scans (nothing else happens in
// the handler: it only stores the signal number, which is async-signal-safe).
namespace suma::cli {

/// Installs the SIGINT / SIGTERM handler. With `second_exits`, the first signal resets the handler
/// (SA_RESETHAND), so that a second one takes the default action and ends the process at once (the
/// user who presses Ctrl-C twice does not wait for the outputs); without it (suma up, which must
/// stop its children in order), every signal only sets the flag.
void installStopHandlers(bool second_exits = true);
/// Whether a stop signal came.
bool stopRequested();
/// The first stop signal's number (SIGINT, SIGTERM), 0 when none came.
int stopSignal();
/// "SIGINT", "SIGTERM" (or "another signal").
const char* signalName(int sig);
/// The exit status a shell gives a process ended by `sig`: 128 + sig (130 for SIGINT, 143 for SIGTERM).
inline int exitCodeForSignal(int sig) { return 128 + sig; }

}  // namespace suma::cli
