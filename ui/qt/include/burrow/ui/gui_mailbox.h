#pragma once
// How a worker thread hands something to the GUI thread: post(f) queues f, and the GUI
// thread runs every queued function in order, from its event loop.
//
// The queue is guarded by a std::mutex, and the wake-up names a slot (no closure travels
// through Qt's event), so every hand-over is ordered by a lock that ThreadSanitizer sees.
// Qt's own queued lambdas are ordered by Qt's internal locks, which it cannot see (Qt is
// not built with TSan): the tsan preset reported each of them as a race.

#include <QObject>
#include <functional>
#include <mutex>
#include <vector>

namespace burrow::ui {

class GuiMailbox : public QObject {
  Q_OBJECT

 public:
  /// Lives in (and delivers to) the thread of `parent`, the GUI's.
  explicit GuiMailbox(QObject* parent) : QObject(parent) {}

  /// Any thread: queues `function` to run on the mailbox's thread. Functions posted to a
  /// mailbox that is destroyed first are dropped, as Qt drops events to a deleted object.
  void post(std::function<void()> function);

 private:
  Q_INVOKABLE void deliver();

  std::mutex mutex_;
  std::vector<std::function<void()>> queue_;
  bool wake_pending_{false};
};

}  // namespace burrow::ui
