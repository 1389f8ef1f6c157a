#pragma once

// Progress of a long job on stderr: on a terminal a single self-updating bar
// with units done, rate and ETA; otherwise (CI logs, pipes) a plain line at
// most every `plain_interval_s` seconds and at the end. Thread-safe.

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace monofrontier {

class Progress {
 public:
  // `total_units`: e.g. runs; `rate_name`: what Advance(.., work) counts per
  // second, e.g. "frames". `out` == nullptr: silent (counts are still kept).
  Progress(std::string label, long total_units, std::string rate_name, FILE* out = stderr);
  ~Progress();  // finishes the bar line

  // `units`: completed units (e.g. a run finished); `work`: rate quantity
  // done since the last call (e.g. frames rendered).
  void Advance(long units, long work = 0);
  void Note(const std::string& message);  // a line above the bar
  void Finish();

  long done() const { return done_; }
  double work_per_s() const;

 private:
  void Print(bool force);
  std::string label_, rate_name_;
  long total_ = 0, done_ = 0, work_ = 0;
  FILE* out_;
  bool tty_ = false, finished_ = false, printed_done_ = false;
  std::chrono::steady_clock::time_point start_, last_print_;
  double plain_interval_s_ = 5.0;
  mutable std::mutex mutex_;
};

}  // namespace monofrontier
