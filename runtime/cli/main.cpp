// robomill: the command line. Each verb lives in its own file under runtime/cli/. The CLI sits on
// top of both the runtime and the generator: it installs the model-file loader.
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "cli/verbs.hpp"
#include "core/error.hpp"
#include "loader.hpp"

namespace {
// Levenshtein distance, for the closest verb to a mistyped one.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = above;
    }
  }
  return row[b.size()];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"robomill: simulation of robotic milling (multibody robot + cutting process)"};
  robomill::install_model_file_loader();
  app.require_subcommand(1);
  app.set_version_flag("--version", ROBOMILL_VERSION);
  robomill::cli::add_model_verbs(app);
  robomill::cli::add_simulation_verbs(app);
  robomill::cli::add_replay_verbs(app);
  robomill::cli::add_milling_verbs(app);
  robomill::cli::add_linear_verbs(app);
  robomill::cli::add_batch_verbs(app);
  robomill::cli::add_plot_verbs(app);
  robomill::cli::add_stability_verbs(app);
  // A first word that is not a verb is named as such, with the closest verb (CLI11 alone would say
  // that a subcommand is required, or that the word was not expected).
  if (argc >= 2 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string closest;
    size_t best = 0;
    bool known = false;
    for (const CLI::App* verb : app.get_subcommands([](CLI::App*) { return true; })) {
      const std::string& name = verb->get_name();
      if (name == word) known = true;
      const size_t d = edit_distance(word, name);
      if (closest.empty() || d < best) closest = name, best = d;
    }
    if (!known) {
      std::cerr << "robomill: unknown command '" << word << "'";
      if (!closest.empty() && best <= std::max<size_t>(2, word.size() / 3)) std::cerr << "; did you mean '" << closest << "'?";
      std::cerr << " (robomill --help lists the commands)\n";
      return 2;
    }
  }
  // An option before any verb (CLI11 would only say that a command is required).
  if (argc >= 2 && argv[1][0] == '-') {
    const std::string word = argv[1];
    if (word != "-h" && word != "--help" && word != "--version") {
      std::cerr << "robomill: unknown option '" << word << "' before the command (robomill --help lists the commands)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end the parse with success; every other parse error is a usage
    // mistake, exit 2 like every other bad input.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const robomill::UserError& e) {
    if (*e.what()) std::cerr << e.what() << "\n";  // (empty: said by another MPI rank)
    return e.exit_code;
  } catch (const std::exception& e) {
    std::cerr << "robomill: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
