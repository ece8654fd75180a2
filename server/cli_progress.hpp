// What `swatchd render` tells the person watching: on a terminal, one progress bar redrawn in
// place (messages print above it); otherwise one plain line per file, for CI logs.
#pragma once

#include <cstdio>
#include <mutex>
#include <string>

namespace swatchd::cli {

class Progress {
 public:
  // bar: redraw a bar on `out` (true only when it is a terminal).
  Progress(std::FILE* out, bool bar, int total_files);
  ~Progress();  // ends the bar's line

  // A file is done; `line` says how ("a.glb: 2 materials x 3 IORs ..."). On a terminal only
  // the bar moves, unless `failed`: a file that was not rendered is also named above it.
  void file_done(const std::string& line, bool failed = false);
  // A warning or an error to show now (above the bar on a terminal).
  void message(const std::string& line);

 private:
  void draw();  // under mu_

  std::mutex mu_;
  std::FILE* out_;
  bool bar_;
  int total_, done_ = 0;
};

}  // namespace swatchd::cli
