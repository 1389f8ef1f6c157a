#pragma once

// Running another program without a shell: a command line split into an
// argument vector once, values substituted into single arguments (so they
// can never add arguments or shell syntax), and the child run in its own
// process group and working folder with a time limit (DESIGN §5.9).

#include <map>
#include <string>
#include <vector>

#include "core/status.h"

namespace monofrontier {

// Splits `command` into words as a POSIX shell would split a simple command,
// without expanding anything: blanks separate words; '...' keeps its text
// literally; "..." too, except that \" and \\ stand for " and \; a
// backslash outside quotes keeps the next character. Errors:
// "unterminated ' quote", "unterminated \" quote", "empty command".
Result<std::vector<std::string>> SplitCommand(const std::string& command);

// Each word with every "{key}" of `values` replaced by its value; a word
// stays one argument whatever the value holds.
std::vector<std::string> SubstituteWords(const std::vector<std::string>& words,
                                         const std::map<std::string, std::string>& values);

struct ProcessOptions {
  std::vector<std::string> argv;  // argv[0] is looked up in PATH unless it holds a '/'
  std::string working_dir;        // the child's current directory; must exist
  std::string stdout_path;        // the child's stdout and stderr go to these files
  std::string stderr_path;        //   (created or truncated)
  double timeout_s = 600.0;       // > 0: after this the whole process group is killed
  Status Check() const;
};

struct ProcessOutcome {
  bool timed_out = false;
  int exit_code = -1;  // when it exited; -1 when killed by a signal
  int signal = 0;      // the signal that ended it, 0 when it exited
  double seconds = 0.0;
  bool ok() const { return !timed_out && signal == 0 && exit_code == 0; }
  // "exit status 2", "killed by signal 11 (Segmentation fault)", "timed out after 5 s".
  std::string Describe(double timeout_s) const;
};

// Runs the program and waits for it (or the time limit). Its process group is
// killed when it ends, so nothing it started outlives it. Errors: the
// program cannot be started ("cannot run \"x\": No such file or directory"),
// the output files cannot be created.
Result<ProcessOutcome> RunProcess(const ProcessOptions& options);

}  // namespace monofrontier
