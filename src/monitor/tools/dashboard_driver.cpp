// Drives the dashboard's browser test (tests/cli/monitor.cmake): writes the
// losing-damping log to OUT_DIR, then monitors it with the dashboard on a
// free loopback port, replayed at SPEED x real time, until the end of the
// log or SIGINT/SIGTERM. The dashboard's address is announced on stderr.
//   monitor_dashboard_driver OUT_DIR [SPEED]
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "lyapcert/error.h"
#include "lyapcert/monitor.h"
#include "lyapcert/simulate.h"
#include "monitor/scenario.h"
#include "stop_signal.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: monitor_dashboard_driver OUT_DIR [SPEED]\n";
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    const std::string log = (dir / "losing_damping.csv").string();
    lyapcert::WriteCsv(lyapcert::Simulate(lyapcert::monitor::LosingDampingSpec(170, 120)), log);
    lyapcert::MonitorOptions options;
    options.source = log;
    options.window = 30;
    options.every = 2;
    options.replay = argc > 2 ? std::atof(argv[2]) : 10.0;
    options.serve = "127.0.0.1:0";
    options.stop = lyapcert::cli::InstallStopSignalHandlers();
    return lyapcert::cli::MonitorExitCode(lyapcert::RunMonitor(options, std::cout, std::cerr));
  } catch (const lyapcert::InputError& error) {
    std::cerr << "error: " << error.what() << "\n";
    return 2;
  }
}
