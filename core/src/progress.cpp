#include "burrow/progress.h"

#include <algorithm>

#include "burrow/error.h"

namespace burrow {

namespace {
constexpr auto report_interval = std::chrono::milliseconds(50);
}

Progress::Progress(ProgressSink* sink, CancelToken token) : sink_(sink), token_(std::move(token)) {}

void Progress::begin_step(std::string_view step) {
  step_ = step;
  if (sink_ != nullptr) {
    *last_report_ = std::chrono::steady_clock::now();
    sink_->on_progress({step_, begin_, {}});
  }
}

void Progress::update(double local_fraction, std::string_view detail) {
  if (sink_ == nullptr) {
    return;
  }
  const double clamped = std::clamp(local_fraction, 0.0, 1.0);
  const auto now = std::chrono::steady_clock::now();
  if (clamped < 1.0 && now - *last_report_ < report_interval) {
    return;
  }
  *last_report_ = now;
  sink_->on_progress({step_, begin_ + (end_ - begin_) * clamped, std::string(detail)});
}

void Progress::message(std::string_view text) const {
  if (sink_ != nullptr) {
    sink_->on_message(text);
  }
}

void Progress::check_cancelled() const {
  if (token_.requested()) {
    throw Cancelled();
  }
}

Progress Progress::sub_range(double begin, double end) const {
  Progress nested = *this;
  nested.begin_ = begin_ + (end_ - begin_) * std::clamp(begin, 0.0, 1.0);
  nested.end_ = begin_ + (end_ - begin_) * std::clamp(end, 0.0, 1.0);
  return nested;
}

}  // namespace burrow
