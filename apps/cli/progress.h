#pragma once
// A terminal progress bar with rate and ETA on stderr; silent when stderr is not a terminal.
#include <chrono>
#include <cstddef>
#include <string>

namespace segue::cli {

class Progress {
 public:
  Progress(std::string label, std::size_t total, std::string unit = "items");
  ~Progress();
  void advance(std::size_t n = 1);
  void set(std::size_t done, std::size_t total);
  void finish();

 private:
  void draw(bool force);
  std::string label_, unit_;
  std::size_t total_, done_ = 0;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace segue::cli
