#include "cli/verbs.hpp"

namespace robomill::cli {
void add_milling_verbs(CLI::App&) {}
}  // namespace robomill::cli
