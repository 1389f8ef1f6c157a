#include "core/process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "core/yaml_fields.h"

extern char** environ;

namespace monofrontier {

Result<std::vector<std::string>> SplitCommand(const std::string& command) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  for (size_t i = 0; i < command.size(); ++i) {
    const char c = command[i];
    if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(word);
      word.clear();
      in_word = false;
      continue;
    }
    in_word = true;
    if (c == '\'') {
      const size_t end = command.find('\'', i + 1);
      if (end == std::string::npos) return Error{"unterminated ' quote"};
      word += command.substr(i + 1, end - i - 1);
      i = end;
    } else if (c == '"') {
      size_t j = i + 1;
      for (; j < command.size() && command[j] != '"'; ++j) {
        if (command[j] == '\\' && j + 1 < command.size() &&
            (command[j + 1] == '"' || command[j + 1] == '\\')) {
          ++j;
        }
        word += command[j];
      }
      if (j >= command.size()) return Error{"unterminated \" quote"};
      i = j;
    } else if (c == '\\' && i + 1 < command.size()) {
      word += command[++i];
    } else {
      word += c;
    }
  }
  if (in_word) words.push_back(word);
  if (words.empty()) return Error{"empty command"};
  return words;
}

std::vector<std::string> SubstituteWords(const std::vector<std::string>& words,
                                         const std::map<std::string, std::string>& values) {
  std::vector<std::string> out;
  out.reserve(words.size());
  for (const std::string& w : words) {
    std::string result;
    for (size_t i = 0; i < w.size();) {
      bool replaced = false;
      if (w[i] == '{') {
        for (const auto& [key, value] : values) {
          const std::string token = "{" + key + "}";
          if (w.compare(i, token.size(), token) == 0) {
            result += value;
            i += token.size();
            replaced = true;
            break;
          }
        }
      }
      if (!replaced) result += w[i++];
    }
    out.push_back(std::move(result));
  }
  return out;
}

Status ProcessOptions::Check() const {
  if (argv.empty() || argv[0].empty()) return Error{"process: argv: must not be empty"};
  if (working_dir.empty()) return Error{"process: working_dir: must not be empty"};
  if (stdout_path.empty() || stderr_path.empty()) {
    return Error{"process: stdout_path, stderr_path: must not be empty"};
  }
  if (!(timeout_s > 0)) {
    return Error{"process: timeout_s: must be > 0, got " + yaml_fields::FormatNumber(timeout_s)};
  }
  return Status::Ok();
}

std::string ProcessOutcome::Describe(double timeout_s) const {
  if (timed_out) return "timed out after " + yaml_fields::FormatNumber(timeout_s) + " s";
  if (signal != 0) {
    return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
  }
  return "exit status " + std::to_string(exit_code);
}

Result<ProcessOutcome> RunProcess(const ProcessOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  struct stat st;
  if (stat(options.working_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return Error{"process: working folder " + options.working_dir + " is not a directory"};
  }
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&actions);
  posix_spawnattr_init(&attr);
  struct Cleanup {
    posix_spawn_file_actions_t* a;
    posix_spawnattr_t* b;
    ~Cleanup() {
      posix_spawn_file_actions_destroy(a);
      posix_spawnattr_destroy(b);
    }
  } cleanup{&actions, &attr};
  const int flags = O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC;
  // Created here first, so that an unwritable path is an error of ours
  // rather than a child that dies before exec.
  for (const std::string* path : {&options.stdout_path, &options.stderr_path}) {
    const int fd = open(path->c_str(), flags, 0644);
    if (fd < 0) return Error{"cannot create " + *path + ": " + std::strerror(errno)};
    close(fd);
  }
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, options.stdout_path.c_str(),
                                   O_WRONLY | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, options.stderr_path.c_str(),
                                   O_WRONLY | O_TRUNC, 0644);
  posix_spawn_file_actions_addchdir_np(&actions, options.working_dir.c_str());
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);  // its own process group, id = its pid

  std::vector<char*> argv;
  for (const std::string& a : options.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = posix_spawnp(&pid, argv[0], &actions, &attr, argv.data(), environ);
  if (rc != 0) return Error{"cannot run \"" + options.argv[0] + "\": " + std::strerror(rc)};

  ProcessOutcome outcome;
  int status = 0;
  while (true) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) return Error{std::string("waitpid: ") + std::strerror(errno)};
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (elapsed >= options.timeout_s) {
      kill(-pid, SIGKILL);
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      outcome.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(-pid, SIGKILL);  // whatever it left running in its group
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!outcome.timed_out) {
    if (WIFEXITED(status)) {
      outcome.exit_code = WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
      outcome.signal = WTERMSIG(status);
    }
  }
  return outcome;
}

}  // namespace monofrontier
