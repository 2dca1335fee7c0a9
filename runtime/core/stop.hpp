#pragma once
// SIGINT / SIGTERM (Ctrl-C, `kill`, Slurm's end of a time limit) ask the work in progress to stop
// cleanly: a simulation ends after its current step and writes what it has, a sweep starts no
// further run, its runs in flight end so ("interrupted"), and it writes sweep.csv and its
// summary. A second signal kills as usual.
#include <atomic>

namespace robomill {

void install_stop_handlers();
// Set by the first SIGINT or SIGTERM after install_stop_handlers() (or by request_stop()).
const std::atomic<bool>& stop_requested();
void request_stop();
// Clears a stop request, for a program that goes on after a stopped run (the Python module).
void clear_stop_request();
// The signal that asked (0: none, or request_stop()).
int stop_signal();

}  // namespace robomill
