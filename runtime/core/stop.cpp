#include "core/stop.hpp"

#include <csignal>

namespace robomill {
namespace {
std::atomic<bool> stop_flag{false};
volatile std::sig_atomic_t stop_signal_number = 0;
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_stop_signal(int signal) {
  stop_signal_number = signal;
  stop_flag.store(true);
}
}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // the second signal takes the default action: the user insists
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

const std::atomic<bool>& stop_requested() { return stop_flag; }
void request_stop() { stop_flag.store(true); }
void clear_stop_request() {
  stop_flag.store(false);
  stop_signal_number = 0;
}
int stop_signal() { return stop_signal_number; }

}  // namespace robomill
