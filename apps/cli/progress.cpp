#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace segue::cli {

Progress::Progress(std::string label, std::size_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::advance(std::size_t n) {
  done_ += n;
  draw(false);
}

void Progress::set(std::size_t done, std::size_t total) {
  done_ = done;
  total_ = total;
  draw(false);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (!tty_) return;
  draw(true);
  std::fputc('\n', stderr);
}

void Progress::draw(bool force) {
  if (!tty_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double secs = std::chrono::duration<double>(now - start_).count();
  const double rate = secs > 0 ? static_cast<double>(done_) / secs : 0;
  const double frac = total_ ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  const int width = 30, fill = static_cast<int>(frac * width);
  std::string bar(static_cast<std::size_t>(fill), '#');
  bar.resize(width, '.');
  const double eta = rate > 0 ? static_cast<double>(total_ - std::min(done_, total_)) / rate : 0;
  std::fprintf(stderr, "\r%s [%s] %zu/%zu %s  %.1f %s/s  ETA %.0fs ", label_.c_str(), bar.c_str(), done_, total_, unit_.c_str(), rate, unit_.c_str(), eta);
  std::fflush(stderr);
}

}  // namespace segue::cli
