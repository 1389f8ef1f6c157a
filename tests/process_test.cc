// Running programs without a shell (core/process.h, DESIGN §5.9).
#include "core/process.h"

#include <signal.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <new>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

#include "core/files.h"
#include "core/parallel.h"
#include "tests/test_util.h"

namespace monofrontier {
namespace {

using Words = std::vector<std::string>;

// `argv` run in `dir`, its output into o.txt and e.txt there.
ProcessOptions InDir(const testing::TempDir& dir, Words argv, double timeout_s = 600) {
  ProcessOptions p;
  p.argv = std::move(argv);
  p.working_dir = dir.path();
  p.stdout_path = dir.File("o.txt");
  p.stderr_path = dir.File("e.txt");
  p.timeout_s = timeout_s;
  return p;
}

TEST(SplitCommand, WordsQuotesAndEscapes) {
  EXPECT_EQ(*SplitCommand("monofrontier detect --dataset {dataset} --out {out}"),
            (Words{"monofrontier", "detect", "--dataset", "{dataset}", "--out", "{out}"}));
  EXPECT_EQ(*SplitCommand("  python3 'my detector.py'\t--x \"a \\\"b\\\" c\" d\\ e "),
            (Words{"python3", "my detector.py", "--x", "a \"b\" c", "d e"}));
  EXPECT_EQ(*SplitCommand("a''b \"\""), (Words{"ab", ""}));
  // Shell syntax is only text: no pipes, redirections, variables or globs.
  EXPECT_EQ(*SplitCommand("echo $HOME | cat > x *"),
            (Words{"echo", "$HOME", "|", "cat", ">", "x", "*"}));
}

TEST(SplitCommand, Errors) {
  EXPECT_EQ(SplitCommand("a 'b").error().message, "unterminated ' quote");
  EXPECT_EQ(SplitCommand("a \"b").error().message, "unterminated \" quote");
  EXPECT_EQ(SplitCommand(" \t ").error().message, "empty command");
}

TEST(SubstituteWords, AValueStaysOneArgumentWhateverItHolds) {
  const std::string evil = "/tmp/a b/it's \"q\"; rm -rf $(x) `y` {out}";
  const Words out = SubstituteWords({"prog", "--dataset", "{dataset}", "x{out}y", "{other}"},
                                    {{"dataset", evil}, {"out", "/o"}});
  // {out} inside the substituted value is not substituted again.
  EXPECT_EQ(out, (Words{"prog", "--dataset", evil, "x/oy", "{other}"}));
}

TEST(RunProcess, ArgumentsWithSpacesAndQuotesArriveIntactInItsOwnFolder) {
  testing::TempDir dir;
  const std::string work = dir.File("work dir 'single' \"double\" $(no)");
  std::filesystem::create_directories(work);
  const std::string dataset = dir.File("data set's \"x\" ; echo injected");
  auto words = SplitCommand(
      "/bin/sh -c 'printf \"%s\\n\" \"$#\" \"$@\" > args.txt; pwd > cwd.txt' sh {dataset} {out}");
  ASSERT_TRUE(words.ok()) << words.error().message;
  ProcessOptions p;
  p.argv = SubstituteWords(*words, {{"dataset", dataset}, {"out", work + "/out"}});
  p.working_dir = work;
  p.stdout_path = dir.File("stdout.txt");
  p.stderr_path = dir.File("stderr.txt");
  p.timeout_s = 30;
  auto r = RunProcess(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->ok()) << r->Describe(p.timeout_s);
  EXPECT_EQ(*ReadFile(work + "/args.txt"), "2\n" + dataset + "\n" + work + "/out\n");
  EXPECT_EQ(*ReadFile(work + "/cwd.txt"), work + "\n");
  EXPECT_FALSE(std::filesystem::exists(dir.File("injected")));
}

TEST(RunProcess, ExitStatusSignalAndStderr) {
  testing::TempDir dir;
  ProcessOptions p = InDir(dir, {"/bin/sh", "-c", "echo out; echo oops >&2; exit 3"});
  auto r = RunProcess(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_FALSE(r->ok());
  EXPECT_EQ(r->exit_code, 3);
  EXPECT_EQ(r->Describe(p.timeout_s), "exit status 3");
  EXPECT_EQ(*ReadFile(dir.File("o.txt")), "out\n");
  EXPECT_EQ(*ReadFile(dir.File("e.txt")), "oops\n");

  p.argv = {"/bin/sh", "-c", "kill -SEGV $$"};
  r = RunProcess(p);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->signal, SIGSEGV);
  EXPECT_EQ(r->Describe(p.timeout_s), "killed by signal 11 (Segmentation fault)");
}

TEST(RunProcess, TimeoutKillsTheWholeProcessGroup) {
  testing::TempDir dir;
  // A child that leaves a grandchild running and then waits.
  const ProcessOptions p = InDir(dir, {"/bin/sh", "-c", "sleep 30 & echo $! > bg.pid; wait"}, 0.5);
  const auto t0 = std::chrono::steady_clock::now();
  auto r = RunProcess(p);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->timed_out);
  EXPECT_EQ(r->Describe(p.timeout_s), "timed out after 0.5 s");
  EXPECT_LT(s, 10.0);  // not the 30 s of the sleeps
  const int bg = std::stoi(*ReadFile(dir.File("bg.pid")));
  bool gone = false;
  for (int i = 0; i < 200 && !gone; ++i) {  // reaped by init shortly after SIGKILL
    gone = kill(bg, 0) != 0 && errno == ESRCH;
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(gone) << "the grandchild " << bg << " outlived the time-out";
}

TEST(RunProcess, Errors) {
  testing::TempDir dir;
  ProcessOptions p = InDir(dir, {"no-such-program-for-monofrontier"});
  EXPECT_EQ(RunProcess(p).error().message,
            "cannot run \"no-such-program-for-monofrontier\": No such file or directory");
  p.argv = {"/bin/true"};
  p.timeout_s = 0;
  EXPECT_EQ(RunProcess(p).error().message, "process: timeout_s: must be > 0, got 0");
  p.timeout_s = 1;
  p.working_dir = dir.File("missing");
  EXPECT_EQ(RunProcess(p).error().message,
            "process: working folder " + dir.File("missing") + " is not a directory");
}

TEST(ScopedOpenCvThreads, SetsAndRestoresOpenCvsThreadCount) {
  const int before = cv::getNumThreads();
  {
    const ScopedOpenCvThreads one(1);
    EXPECT_EQ(cv::getNumThreads(), 1);
    {
      const ScopedOpenCvThreads unchanged(0);  // n <= 0 leaves it
      EXPECT_EQ(cv::getNumThreads(), 1);
    }
    EXPECT_EQ(cv::getNumThreads(), 1);
  }
  EXPECT_EQ(cv::getNumThreads(), before);
}

// An exception thrown on a worker thread (OpenCV, the allocator, anything)
// is the batch's error, never std::terminate (DESIGN §8.3).
TEST(ForEachParallel, ExceptionsOfWorkersBecomeTheError) {
  for (const int jobs : {1, 2}) {
    const auto throwing = [&](int kind) {
      return ForEachParallel(
          4, jobs, [](int) { return Status::Ok(); },
          [&](int, size_t item) -> Status {
            if (item != 2) return Status::Ok();
            if (kind == 0) throw std::bad_alloc();
            if (kind == 1) throw std::runtime_error("disk on fire");
            throw 42;
          });
    };
    Status s = throwing(0);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().message, "unexpected exception: std::bad_alloc") << jobs;
    s = throwing(1);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().message, "unexpected exception: disk on fire") << jobs;
    s = throwing(2);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().message, "unexpected exception (not a std::exception)") << jobs;
    const Status init = ForEachParallel(
        3, jobs, [](int) -> Status { throw std::runtime_error("no context"); },
        [](int, size_t) { return Status::Ok(); });
    ASSERT_FALSE(init.ok());
    EXPECT_EQ(init.error().message, "unexpected exception: no context") << jobs;
  }
}

}  // namespace
}  // namespace monofrontier
