#pragma once
// Progress on the terminal: a redrawn bar when stderr is a terminal, plain lines in logs.

#include <chrono>
#include <cstdio>
#include <string>

#include "burrow/progress.h"

namespace burrow::cli {

enum class Verbosity { quiet, normal, verbose };

class TerminalProgress : public ProgressSink {
 public:
  TerminalProgress(Verbosity verbosity, CancelToken token);
  ~TerminalProgress() override;

  void on_progress(const ProgressEvent& event) override;
  void on_message(std::string_view message) override;
  /// Ends the current bar line, if any.
  void finish();

  [[nodiscard]] Progress progress() { return Progress(this, token_); }

 private:
  void poll_interrupt();
  Verbosity verbosity_;
  CancelToken token_;
  bool terminal_;
  bool bar_open_{false};
  int last_logged_percent_{-1};
  std::chrono::steady_clock::time_point last_logged_{};
  std::string last_step_;
};

/// Installs a SIGINT/SIGTERM handler whose only effect is that the next progress report
/// requests cancellation; stages then stop at a safe point.
void install_interrupt_handler();

}  // namespace burrow::cli
