#include "burrow/ui/gui_mailbox.h"

#include <QMetaObject>

namespace burrow::ui {

void GuiMailbox::post(std::function<void()> function) {
  bool wake = false;
  {
    const std::lock_guard lock(mutex_);
    queue_.push_back(std::move(function));
    wake = !wake_pending_;
    wake_pending_ = true;
  }
  if (wake)  // by name: the event carries no closure of ours
    QMetaObject::invokeMethod(this, "deliver", Qt::QueuedConnection);
}

void GuiMailbox::deliver() {
  std::vector<std::function<void()>> now;
  {
    const std::lock_guard lock(mutex_);
    now.swap(queue_);
    wake_pending_ = false;
  }
  for (auto& function : now)
    function();
}

}  // namespace burrow::ui
