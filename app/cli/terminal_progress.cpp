#include "terminal_progress.h"

#include <unistd.h>

#include <cmath>
#include <csignal>

namespace burrow::cli {

namespace {
// Written by the signal handler, read by the progress sink: the one place a signal can
// reach the program, so it is a lock-free flag at file scope.
volatile std::sig_atomic_t interrupted = 0;
void on_signal(int) {
  interrupted = 1;
}
}  // namespace

void install_interrupt_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

TerminalProgress::TerminalProgress(Verbosity verbosity, CancelToken token)
    : verbosity_(verbosity), token_(std::move(token)), terminal_(::isatty(STDERR_FILENO) == 1) {}

TerminalProgress::~TerminalProgress() {
  finish();
}

void TerminalProgress::poll_interrupt() {
  if (interrupted != 0) {
    token_.request();
  }
}

void TerminalProgress::on_progress(const ProgressEvent& event) {
  poll_interrupt();
  if (verbosity_ == Verbosity::quiet) {
    return;
  }
  const int percent = static_cast<int>(std::floor(event.fraction * 100.0));
  if (terminal_) {
    constexpr int width = 30;
    const int filled = static_cast<int>(event.fraction * width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, ' ');
    std::fprintf(stderr, "\r\033[K[%s] %3d%% %s%s%s", bar.c_str(), percent, event.step.c_str(),
                 event.detail.empty() ? "" : ": ", event.detail.c_str());
    std::fflush(stderr);
    bar_open_ = true;
    return;
  }
  // Logs: a line per step, per 10 % and per half minute (a frame of a simulation can take
  // longer than that without moving the percentage), not a line per update.
  const auto now = std::chrono::steady_clock::now();
  if (event.step != last_step_ || percent / 10 != last_logged_percent_ / 10 ||
      now - last_logged_ >= std::chrono::seconds(30) || verbosity_ == Verbosity::verbose) {
    last_logged_ = now;
    std::fprintf(stderr, "progress: %3d%% %s%s%s\n", percent, event.step.c_str(),
                 event.detail.empty() ? "" : ": ", event.detail.c_str());
    last_step_ = event.step;
    last_logged_percent_ = percent;
  }
}

void TerminalProgress::on_message(std::string_view message) {
  poll_interrupt();
  if (verbosity_ == Verbosity::quiet) {
    return;
  }
  finish();
  std::fprintf(stderr, "%.*s\n", static_cast<int>(message.size()), message.data());
}

void TerminalProgress::finish() {
  if (bar_open_) {
    std::fprintf(stderr, "\n");
    bar_open_ = false;
  }
}

}  // namespace burrow::cli
