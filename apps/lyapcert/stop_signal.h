// lyapcert command-line tool: SIGINT/SIGTERM for `lyapcert monitor`. The
// library polls a flag (MonitorOptions::stop) and never touches signals; the
// process that owns them (main, a test driver) installs the handler and maps
// the run's end to an exit code (docs/monitor.md, "Exit codes").
#pragma once

#include <atomic>

#include "lyapcert/monitor.h"

namespace lyapcert::cli {

/// Installs SIGINT and SIGTERM handlers that set the returned flag (for
/// MonitorOptions::stop) and record the signal, and ignores SIGPIPE.
const std::atomic<bool>* InstallStopSignalHandlers();

/// The signal that set the flag (0 if none).
int StopSignal();

/// The exit code of `lyapcert monitor`: 128 + the signal after a stop
/// request (130 SIGINT, 143 SIGTERM), 2 when the last certificate could not
/// be written, else 0 (the source ended or went idle).
int MonitorExitCode(const MonitorSummary& summary);

}  // namespace lyapcert::cli
