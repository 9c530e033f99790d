#include "burrow/ui/job_runner.h"

#include <QCoreApplication>
#include <QEventLoop>
#include <QMetaObject>

#include "burrow/error.h"
#include "burrow/ui/gui_mailbox.h"

namespace burrow::ui {

// Forwards progress from the worker thread to the runner's (GUI) thread.
class JobRunner::Sink : public ProgressSink {
 public:
  explicit Sink(JobRunner* runner) : runner_(runner) {}
  void on_progress(const ProgressEvent& e) override {
    const QString step = QString::fromStdString(e.step);
    const QString detail = QString::fromStdString(e.detail);
    const double fraction = e.fraction;
    runner_->mailbox_->post(
        [r = runner_, fraction, step, detail] { Q_EMIT r->progressed(fraction, step, detail); });
  }
  void on_message(std::string_view message) override {
    const QString text = QString::fromUtf8(message.data(), static_cast<qsizetype>(message.size()));
    runner_->mailbox_->post([r = runner_, text] { Q_EMIT r->messaged(r->name_, text); });
  }

 private:
  JobRunner* runner_;
};

JobRunner::JobRunner(QObject* parent)
    : QObject(parent), sink_(std::make_unique<Sink>(this)), mailbox_(new GuiMailbox(this)) {}

JobRunner::~JobRunner() {
  token_.request();
  if (worker_.joinable()) {
    worker_.join();
  }
}

bool JobRunner::start(const QString& name, Work work, Apply apply, bool reads_project) {
  if (busy_) {
    return false;
  }
  if (worker_.joinable()) {
    worker_.join();  // the previous job has delivered its result already
  }
  busy_ = true;
  reads_project_ = reads_project;
  name_ = name;
  token_ = CancelToken{};
  Q_EMIT started(name);
  worker_ = std::thread([this, name, work = std::move(work), apply = std::move(apply),
                         progress = Progress(sink_.get(), token_)]() mutable {
    bool ok = false, cancelled = false;
    QString message;
    try {
      work(progress);
      ok = true;
    } catch (const Cancelled&) {
      cancelled = true;
    } catch (const Error& e) {
      message = QString::fromStdString(e.what());
    } catch (const std::exception& e) {
      message = QStringLiteral("internal error: %1").arg(QString::fromStdString(e.what()));
    }
    mailbox_->post([this, name, ok, cancelled, message, apply = std::move(apply)]() mutable {
      deliver(name, ok, cancelled, message, std::move(apply));
    });
  });
  return true;
}

void JobRunner::deliver(const QString& name, bool ok, bool cancelled, const QString& message,
                        Apply apply) {
  QString failure = message;
  if (ok && apply) {
    try {
      apply();
    } catch (const std::exception& e) {
      ok = false;
      failure = QString::fromStdString(e.what());
    }
  }
  busy_ = false;
  Q_EMIT finished(name, ok, cancelled, failure);
}

void JobRunner::cancel() {
  if (busy_) {
    token_.request();
  }
}

void JobRunner::wait_for_idle() {
  while (busy_) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  }
}

}  // namespace burrow::ui
