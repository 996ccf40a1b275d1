#pragma once
// A terminal progress bar for long runs, written to stderr. Quiet when stderr
// is not a terminal except for a line every 10 %, so CI logs stay short.
// With a rate unit ("frames/s") it also shows the steps per second and, on a
// terminal, the time left.
#include <chrono>
#include <cstddef>
#include <string>

namespace popslam {

class Progress {
 public:
  Progress(std::string label, std::size_t total, bool enabled = true, std::string rate_unit = "");
  ~Progress();
  void step(std::size_t n = 1);
  void finish();
  std::size_t done() const { return done_; }

 private:
  void draw(bool force);
  std::string label_, rate_unit_;
  std::size_t total_, done_ = 0;
  bool enabled_, tty_, finished_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace popslam
