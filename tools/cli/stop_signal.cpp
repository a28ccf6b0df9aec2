#include "stop_signal.hpp"

#include <csignal>

namespace suma::cli {

namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void onStopSignal(int sig) {
  if (g_signal == 0) g_signal = sig;
}

}  // namespace

void installStopHandlers(bool second_exits) {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = second_exits ? SA_RESETHAND : 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stopRequested() { return g_signal != 0; }

int stopSignal() { return static_cast<int>(g_signal); }

const char* signalName(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "another signal";
  }
}

}  // namespace suma::cli
