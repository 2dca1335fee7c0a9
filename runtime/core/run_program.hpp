#pragma once
// Runs a program with an argument vector, no shell: no text of a model file, a path or an
// environment variable is ever read as shell syntax ($(...), backticks, quotes, ;).
#include <cerrno>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

extern char** environ;

namespace robomill {

// posix_spawn's argument vector: argv's texts, then a null pointer (argv must outlive it).
inline std::vector<char*> spawn_arguments(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  return args;
}

// Starts argv[0] (searched on PATH when it has no '/'), its standard error (and output, when
// `stdout_too`) written to `log_file` (truncated first) if that is not empty. Returns the process id, -1 if it
// could not be started.
inline pid_t start_program(const std::vector<std::string>& argv, const std::string& log_file = "",
                           bool stdout_too = false) {
  if (argv.empty()) return -1;
  std::vector<char*> args = spawn_arguments(argv);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!log_file.empty()) {
    posix_spawn_file_actions_addopen(&actions, 2, log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (stdout_too) posix_spawn_file_actions_adddup2(&actions, 2, 1);
  }
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// The exit code of a started program (-1: not started, killed by a signal or not waitable).
inline int wait_program(pid_t pid) {
  if (pid <= 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Starts argv[0] in a session of its own (a Ctrl-C at the terminal does not reach it, and it
// outlives the caller), standard input from /dev/null, standard output and error to `log_file`.
// Nobody waits for it: when the caller exits it is reparented. Returns the process id, -1 if it
// could not be started.
inline pid_t start_detached_program(const std::vector<std::string>& argv, const std::string& log_file) {
  if (argv.empty()) return -1;
  std::vector<char*> args = spawn_arguments(argv);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSID);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, args[0], &actions, &attributes, args.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

inline int run_program(const std::vector<std::string>& argv, const std::string& log_file = "",
                       bool stdout_too = false) {
  const pid_t pid = start_program(argv, log_file, stdout_too);
  if (pid <= 0 && !log_file.empty())  // the log says why, for the user who reads it
    if (std::FILE* f = std::fopen(log_file.c_str(), "w")) {
      std::fprintf(f, "cannot start '%s' (not found on PATH, or not executable)\n", argv.empty() ? "" : argv[0].c_str());
      std::fclose(f);
    }
  return wait_program(pid);
}

// A command given as one string in an environment variable (CXX="ccache g++"): split at spaces
// and tabs only, each word one argument (no quotes, no expansions).
inline std::vector<std::string> split_words(const std::string& text) {
  std::vector<std::string> words;
  std::string word;
  for (char c : text) {
    if (c == ' ' || c == '\t') {
      if (!word.empty()) words.push_back(word);
      word.clear();
    } else {
      word += c;
    }
  }
  if (!word.empty()) words.push_back(word);
  return words;
}

}  // namespace robomill
