#pragma once
// Progress reporting and cancellation for every long stage.
//
// A stage receives a `Progress&`. It announces its steps with `begin_step`, reports the
// completed fraction with `update`, and calls `check_cancelled()` at points where
// stopping is safe; that throws `burrow::Cancelled`. `sub_range` hands a nested stage
// its slice of the overall fraction, so stages compose without knowing their callers.
// Front ends (the CLI's progress bar, the app's status bar) implement `ProgressSink`.

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <string_view>

namespace burrow {

/// A flag shared between the thread that runs a stage and the one that may stop it.
/// Copies share the same flag; requesting is thread-safe and cannot be undone.
class CancelToken {
 public:
  CancelToken() : flag_(std::make_shared<std::atomic<bool>>(false)) {}
  void request() const { flag_->store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool requested() const { return flag_->load(std::memory_order_relaxed); }

 private:
  std::shared_ptr<std::atomic<bool>> flag_;
};

/// One progress report. `fraction` is in [0, 1] over the whole operation.
struct ProgressEvent {
  std::string step;    ///< what is being done now, e.g. "writing avatars"
  double fraction{0};  ///< completed fraction of the whole operation
  std::string detail;  ///< optional short detail, e.g. "frame 3/12"
};

/// Receives progress reports. Called on the thread that runs the stage; implementations
/// that touch a GUI must forward the event to their own thread.
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  virtual void on_progress(const ProgressEvent& event) = 0;
  /// A message worth logging that is not a fraction (a warning, a measured figure).
  virtual void on_message(std::string_view /*message*/) {}
};

/// The handle a stage reports through. Cheap to copy; a default-constructed Progress
/// reports nowhere and never cancels.
class Progress {
 public:
  Progress() = default;
  Progress(ProgressSink* sink, CancelToken token);

  /// Names the step that starts now; reported at the current fraction.
  void begin_step(std::string_view step);
  /// Reports `local_fraction` (0..1) of this Progress's range. Reports to the sink are
  /// throttled to about 20 per second, except the first and the last (1.0).
  void update(double local_fraction, std::string_view detail = {});
  void message(std::string_view text) const;
  /// Throws `Cancelled` when cancellation was requested.
  void check_cancelled() const;
  [[nodiscard]] bool cancelled() const { return token_.requested(); }

  /// A Progress for a nested stage that covers [begin, end] of this one's range.
  [[nodiscard]] Progress sub_range(double begin, double end) const;

  [[nodiscard]] const CancelToken& token() const { return token_; }

 private:
  ProgressSink* sink_{nullptr};
  CancelToken token_;
  double begin_{0};
  double end_{1};
  std::string step_;
  // Shared by sub-ranges so throttling is global to one operation.
  std::shared_ptr<std::chrono::steady_clock::time_point> last_report_ =
      std::make_shared<std::chrono::steady_clock::time_point>();
};

}  // namespace burrow
