#include "server/cli_progress.hpp"

namespace swatchd::cli {

Progress::Progress(std::FILE* out, bool bar, int total_files)
    : out_(out), bar_(bar), total_(total_files) {
  std::lock_guard lock(mu_);
  if (bar_) draw();
}

Progress::~Progress() {
  std::lock_guard lock(mu_);
  if (bar_) std::fputc('\n', out_);
  std::fflush(out_);
}

void Progress::draw() {
  constexpr int kWidth = 30;
  const int filled = total_ > 0 ? done_ * kWidth / total_ : kWidth;
  std::string bar(std::size_t(filled), '#');
  bar.append(std::size_t(kWidth - filled), '.');
  // \r and "erase to the end of the line": the bar overwrites itself.
  std::fprintf(out_, "\r\x1b[K[%s] %d/%d files", bar.c_str(), done_, total_);
  std::fflush(out_);
}

void Progress::file_done(const std::string& line, bool failed) {
  std::lock_guard lock(mu_);
  ++done_;
  if (bar_) {
    if (failed) std::fprintf(out_, "\r\x1b[K%s\n", line.c_str());
    draw();
  } else {
    std::fprintf(out_, "[%d/%d] %s\n", done_, total_, line.c_str());
    std::fflush(out_);
  }
}

void Progress::message(const std::string& line) {
  std::lock_guard lock(mu_);
  if (bar_) std::fputs("\r\x1b[K", out_);
  std::fprintf(out_, "%s\n", line.c_str());
  if (bar_) draw();
  std::fflush(out_);
}

}  // namespace swatchd::cli
