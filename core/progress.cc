#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace monofrontier {

Progress::Progress(std::string label, long total_units, std::string rate_name, FILE* out)
    : label_(std::move(label)), rate_name_(std::move(rate_name)), total_(total_units), out_(out) {
  tty_ = out_ != nullptr && ::isatty(::fileno(out_)) != 0;
  start_ = last_print_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { Finish(); }

double Progress::work_per_s() const {
  std::lock_guard<std::mutex> lock(mutex_);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return s > 0 ? work_ / s : 0.0;
}

void Progress::Advance(long units, long work) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += units;
  work_ += work;
  Print(units > 0 && done_ == total_);
}

void Progress::Note(const std::string& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (out_ == nullptr) return;
  if (tty_) std::fprintf(out_, "\r\033[K");
  std::fprintf(out_, "%s\n", message.c_str());
  Print(true);
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (out_ == nullptr) return;
  if (!(total_ > 0 && done_ == total_ && printed_done_)) Print(true);
  if (tty_) std::fprintf(out_, "\n");
  std::fflush(out_);
}

void Progress::Print(bool force) {
  if (out_ == nullptr) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (!force && since < (tty_ ? 0.1 : plain_interval_s_)) return;
  last_print_ = now;
  printed_done_ = done_ == total_;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? work_ / elapsed : 0.0;
  const double fraction = total_ > 0 ? static_cast<double>(done_) / total_ : 1.0;
  const double eta = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  char eta_text[32];
  if (done_ == 0) {
    std::snprintf(eta_text, sizeof(eta_text), "--:--");
  } else {
    const long e = std::lround(eta);
    std::snprintf(eta_text, sizeof(eta_text), "%02ld:%02ld", e / 60, e % 60);
  }
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(std::floor(fraction * kWidth));
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    std::fprintf(out_, "\r\033[K%s [%s] %ld/%ld  %.0f %s/s  ETA %s", label_.c_str(), bar.c_str(),
                 done_, total_, rate, rate_name_.c_str(), eta_text);
  } else {
    std::fprintf(out_, "%s: %ld/%ld done, %.0f %s/s, ETA %s\n", label_.c_str(), done_, total_,
                 rate, rate_name_.c_str(), eta_text);
  }
  std::fflush(out_);
}

}  // namespace monofrontier
