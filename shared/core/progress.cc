#include "shared/core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace longmap::core {
namespace {

std::string FormatSeconds(double s) {
  char buf[32];
  if (s < 60.0) {
    std::snprintf(buf, sizeof(buf), "%.1fs", s);
  } else {
    const int total = static_cast<int>(s + 0.5);
    std::snprintf(buf, sizeof(buf), "%dm%02ds", total / 60, total % 60);
  }
  return buf;
}

}  // namespace

ProgressReporter::ProgressReporter(ProgressOptions options)
    : ProgressReporter(std::move(options), &std::cerr, isatty(STDERR_FILENO) == 1,
                       &MonotonicClock::Instance()) {}

ProgressReporter::ProgressReporter(ProgressOptions options, std::ostream* out, bool terminal,
                                   const Clock* clock)
    : options_(std::move(options)), out_(out), terminal_(terminal), clock_(clock),
      start_ns_(clock->NowNs()), last_print_ns_(start_ns_) {}

ProgressReporter::~ProgressReporter() {
  if (!finished_) Finish();
}

void ProgressReporter::Update(int64_t done) {
  done_ = done;
  const TimeNs now = clock_->NowNs();
  const double interval = terminal_ ? options_.bar_interval_s : options_.line_interval_s;
  if (NsToSeconds(now - last_print_ns_) >= interval) {
    last_print_ns_ = now;
    Print();
  }
}

void ProgressReporter::Finish(const std::string& summary) {
  if (finished_) return;
  finished_ = true;
  const double elapsed = NsToSeconds(clock_->NowNs() - start_ns_);
  const double rate = elapsed > 0.0 ? done_ / elapsed : 0.0;
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%s: %lld in %s (%.1f/s)", options_.label.c_str(),
                static_cast<long long>(done_), FormatSeconds(elapsed).c_str(), rate);
  if (terminal_) *out_ << "\r\033[K";
  *out_ << buf << (summary.empty() ? "" : ", ") << summary << "\n" << std::flush;
}

void ProgressReporter::Print() {
  const double elapsed = NsToSeconds(clock_->NowNs() - start_ns_);
  const double rate = elapsed > 0.0 ? done_ / elapsed : 0.0;
  std::string eta = "?";
  double fraction = 0.0;
  if (options_.total > 0) {
    fraction = std::clamp(static_cast<double>(done_) / options_.total, 0.0, 1.0);
    if (rate > 0.0) eta = FormatSeconds(std::max<int64_t>(options_.total - done_, 0) / rate);
  }
  char buf[200];
  if (options_.total > 0) {
    std::snprintf(buf, sizeof(buf), "%s: %lld/%lld (%.0f%%) %.1f/s ETA %s", options_.label.c_str(),
                  static_cast<long long>(done_), static_cast<long long>(options_.total),
                  100.0 * fraction, rate, eta.c_str());
  } else {
    std::snprintf(buf, sizeof(buf), "%s: %lld %.1f/s", options_.label.c_str(),
                  static_cast<long long>(done_), rate);
  }
  if (terminal_) {
    constexpr int kBarWidth = 30;
    const int filled = static_cast<int>(fraction * kBarWidth);
    std::string bar = options_.total > 0
                          ? "[" + std::string(filled, '#') + std::string(kBarWidth - filled, '.') + "] "
                          : "";
    *out_ << "\r\033[K" << bar << buf << std::flush;
  } else {
    *out_ << buf << "\n" << std::flush;
  }
}

}  // namespace longmap::core
