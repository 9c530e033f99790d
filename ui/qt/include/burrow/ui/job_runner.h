#pragma once
// Runs core stages on a worker thread so that the GUI thread never waits on computation.
//
// One job at a time: the work function runs on a std::thread with a Progress whose reports
// arrive on the GUI thread as signals; `finished` is emitted on the GUI thread afterwards,
// where the job's result is applied. `cancel()` requests cancellation; stages stop at their
// next safe point and leave the project as it was.

#include <QObject>
#include <QString>
#include <functional>
#include <memory>
#include <thread>

#include "burrow/progress.h"

namespace burrow::ui {

class GuiMailbox;

class JobRunner : public QObject {
  Q_OBJECT

 public:
  /// Runs on the worker thread; throws to fail (burrow::Error → its message).
  using Work = std::function<void(Progress progress)>;
  /// Runs on the GUI thread after Work returned normally.
  using Apply = std::function<void()>;

  explicit JobRunner(QObject* parent = nullptr);
  ~JobRunner() override;

  /// Starts a job; returns false (and starts nothing) while another job runs.
  /// `reads_project`: the work reads the window's project in place (saving, stages), so
  /// edits must wait; false for work on copies (loading a scan, rendering a movie).
  bool start(const QString& name, Work work, Apply apply = {}, bool reads_project = true);
  void cancel();
  [[nodiscard]] bool busy() const { return busy_; }
  /// A job runs that reads the project in place: edits wait for it.
  [[nodiscard]] bool reading_project() const { return busy_ && reads_project_; }
  /// Blocks until the running job, if any, has finished and `finished` was emitted.
  /// For tests and for --screenshot; the GUI never calls it.
  void wait_for_idle();

 Q_SIGNALS:
  void started(const QString& name);
  void progressed(double fraction, const QString& step, const QString& detail);
  /// A line the work logged (a warning, a measured figure: Progress::message).
  void messaged(const QString& name, const QString& message);
  /// `ok` false: `message` says why (empty when cancelled is true).
  void finished(const QString& name, bool ok, bool cancelled, const QString& message);

 private:
  class Sink;
  void deliver(const QString& name, bool ok, bool cancelled, const QString& message, Apply apply);

  std::unique_ptr<Sink> sink_;
  GuiMailbox* mailbox_;  ///< the worker's results and progress, to this (the GUI) thread
  std::thread worker_;
  CancelToken token_;
  bool busy_{false};
  bool reads_project_{false};
  QString name_;  ///< of the running job
};

}  // namespace burrow::ui
