#include "popslam/core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace popslam {

Progress::Progress(std::string label, std::size_t total, bool enabled, std::string rate_unit)
    : label_(std::move(label)),
      rate_unit_(std::move(rate_unit)),
      total_(total),
      enabled_(enabled && total > 0),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::step(std::size_t n) {
  done_ += n;
  draw(false);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (!enabled_) return;
  draw(true);
  if (tty_) std::fputc('\n', stderr);
}

void Progress::draw(bool force) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
  char rate_text[64] = "";
  if (!rate_unit_.empty()) std::snprintf(rate_text, sizeof rate_text, ", %.1f %s", rate, rate_unit_.c_str());
  if (tty_) {
    if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    const int width = 30, filled = static_cast<int>(frac * width);
    char left[32] = "";
    if (!rate_unit_.empty() && rate > 0 && done_ < total_)
      std::snprintf(left, sizeof left, ", %.0fs left", static_cast<double>(total_ - done_) / rate);
    std::fprintf(stderr, "\r%s [%.*s%*s] %zu/%zu %.1fs%s%s   ", label_.c_str(), filled,
                 "==============================", width - filled, "", done_, total_, elapsed, rate_text, left);
  } else {
    const int decile = static_cast<int>(frac * 10);
    if (decile == last_decile_ && !force) return;
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %zu/%zu (%.1fs%s)\n", label_.c_str(), done_, total_, elapsed, rate_text);
  }
  std::fflush(stderr);
}

}  // namespace popslam
