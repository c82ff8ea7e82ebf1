#pragma once

// Progress of a long offline step (DESIGN.md): a bar redrawn in place on a terminal, or a periodic
// line with rate and ETA when stderr is a file or a pipe (CI logs), then a one-line summary.

#include <cstdint>
#include <ostream>
#include <string>

#include "shared/core/time.h"

namespace longmap::core {

struct ProgressOptions {
  std::string label = "progress";  // what is counted: "frames", "vertices", ...
  int64_t total = 0;               // items expected; 0 when unknown (no ETA, no bar)
  double line_interval_s = 2.0;    // seconds between lines when not on a terminal
  double bar_interval_s = 0.1;     // seconds between redraws on a terminal
};

class ProgressReporter {
 public:
  // Writes to std::cerr, as a bar if stderr is a terminal.
  explicit ProgressReporter(ProgressOptions options);
  // The seam for tests: any stream, terminal or not, any clock.
  ProgressReporter(ProgressOptions options, std::ostream* out, bool terminal, const Clock* clock);

  // Sets the number of items done so far; prints when the interval has passed.
  void Update(int64_t done);
  void Add(int64_t n = 1) { Update(done_ + n); }
  // Prints "<label>: <done> in <s> s (<rate>/s)<, summary>" once.
  void Finish(const std::string& summary = "");
  ~ProgressReporter();

  int64_t done() const { return done_; }

 private:
  void Print();

  ProgressOptions options_;
  std::ostream* out_;
  bool terminal_;
  const Clock* clock_;
  TimeNs start_ns_;
  TimeNs last_print_ns_;
  int64_t done_ = 0;
  bool finished_ = false;
};

}  // namespace longmap::core
