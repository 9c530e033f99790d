#include "burrow/ui/tunnel_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QTableWidget>
#include <QVBoxLayout>
#include <cmath>
#include <numbers>

namespace burrow::ui {

QString tunnel_metrics_text(const Tunnel& t) {
  if (t.samples.empty()) {
    return QObject::tr("%1 knots, not derived").arg(t.knots.size());
  }
  double angle = 0, radius = 0, aspect = 0, wall = 0;
  std::size_t walls = 0;
  for (const TunnelSample& s : t.samples) {
    angle += s.digging_angle;
    radius += s.radius;
    aspect += s.aspect_ratio;
    if (s.wall_radius > 0) {
      wall += s.wall_radius;
      ++walls;
    }
  }
  const double n = static_cast<double>(t.samples.size());
  return QObject::tr(
             "length %1 mm · digging %2° · radius %3 mm (hull), %4 mm (wall) · aspect %5 · %6 "
             "knots")
      .arg(t.samples.back().arc_length * 1e3, 0, 'f', 2)
      .arg(angle / n * 180 / std::numbers::pi, 0, 'f', 1)
      .arg(radius / n * 1e3, 0, 'f', 3)
      .arg(walls == 0 ? 0.0 : wall / static_cast<double>(walls) * 1e3, 0, 'f', 3)
      .arg(aspect / n, 0, 'f', 2)
      .arg(t.knots.size());
}

TunnelPanel::TunnelPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("tunnelPanel");
  auto* column = new QVBoxLayout(this);
  choice_ = new QComboBox(this);
  choice_->setObjectName("tunnelChoice");
  choice_->setToolTip(tr("The tunnel to edit: its knots are the handles in the 3D view"));
  column->addWidget(choice_);
  metrics_ = new QLabel(this);
  metrics_->setObjectName("tunnelMetrics");
  metrics_->setWordWrap(true);
  column->addWidget(metrics_);
  lock_ = new QCheckBox(tr("Locked (knot edits refused)"), this);
  lock_->setObjectName("tunnelLock");
  column->addWidget(lock_);
  table_ = new QTableWidget(0, 3, this);
  table_->setObjectName("knotTable");
  table_->setHorizontalHeaderLabels({tr("x (mm)"), tr("y (mm)"), tr("z (mm)")});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setToolTip(
      tr("The spline's control points; type a coordinate to move one. In the 3D "
         "view: drag a knot, Ctrl-click the curve to insert one, Shift-click a "
         "knot to delete it."));
  column->addWidget(table_, 1);
  auto* buttons = new QHBoxLayout;
  insert_ = new QPushButton(tr("Insert After"), this);
  insert_->setToolTip(tr("A new knot halfway between the selected knot and the next"));
  delete_ = new QPushButton(tr("Delete Knot"), this);
  buttons->addWidget(insert_);
  buttons->addWidget(delete_);
  column->addLayout(buttons);

  connect(choice_, &QComboBox::currentIndexChanged, this, [this] {
    if (project_ != nullptr) {
      refresh_tunnel(*project_);
    }
    Q_EMIT selection_changed(selected_id());
  });
  connect(lock_, &QCheckBox::toggled, this, [this](bool on) {
    const int t = selected_index();
    if (!filling_ && t >= 0) {
      tunnel::KnotEdit edit;
      edit.kind = on ? tunnel::KnotEdit::Kind::lock : tunnel::KnotEdit::Kind::unlock;
      Q_EMIT edit_requested(static_cast<std::size_t>(t), edit);
    }
  });
  connect(table_, &QTableWidget::itemChanged, this, [this](QTableWidgetItem* item) {
    const int t = selected_index();
    if (filling_ || t < 0 || project_ == nullptr) {
      return;
    }
    const Tunnel& tunnel = project_->tunnels[static_cast<std::size_t>(t)];
    const auto k = static_cast<std::size_t>(item->row());
    bool ok = false;
    const double mm = item->text().toDouble(&ok);
    tunnel::KnotEdit edit;
    edit.kind = tunnel::KnotEdit::Kind::move;
    edit.knot = k;
    edit.position = tunnel.knots[k];
    edit.position[static_cast<std::size_t>(item->column())] = ok ? mm * 1e-3 : std::nan("");
    Q_EMIT edit_requested(static_cast<std::size_t>(t), edit);
  });
  connect(delete_, &QPushButton::clicked, this, [this] {
    const int t = selected_index();
    if (t >= 0 && table_->currentRow() >= 0) {
      tunnel::KnotEdit edit;
      edit.kind = tunnel::KnotEdit::Kind::remove;
      edit.knot = static_cast<std::size_t>(table_->currentRow());
      Q_EMIT edit_requested(static_cast<std::size_t>(t), edit);
    }
  });
  connect(insert_, &QPushButton::clicked, this, [this] {
    const int t = selected_index();
    const int row = table_->currentRow();
    if (t < 0 || row < 0 || project_ == nullptr) {
      return;
    }
    const Tunnel& tunnel = project_->tunnels[static_cast<std::size_t>(t)];
    const auto k = static_cast<std::size_t>(row);
    const Vec3& a = tunnel.knots[k];
    const Vec3& b = tunnel.knots[std::min(k + 1, tunnel.knots.size() - 1)];
    tunnel::KnotEdit edit;
    edit.kind = tunnel::KnotEdit::Kind::insert;
    edit.knot = k + 1;
    edit.position = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
    Q_EMIT edit_requested(static_cast<std::size_t>(t), edit);
  });
}

void TunnelPanel::show_project(const Project& project) {
  project_ = &project;
  const int keep = selected_id();
  {
    const QSignalBlocker block(choice_);
    choice_->clear();
    choice_->addItem(tr("All tunnels"), -1);
    for (const Tunnel& t : project.tunnels) {
      choice_->addItem(tr("Tunnel %1").arg(t.id), t.id);
    }
    const int at = choice_->findData(keep);
    choice_->setCurrentIndex(at >= 0 ? at : (project.tunnels.empty() ? 0 : 1));
  }
  refresh_tunnel(project);
  if (selected_id() != keep) {
    Q_EMIT selection_changed(selected_id());
  }
}

void TunnelPanel::refresh_tunnel(const Project& project) {
  project_ = &project;
  filling_ = true;
  const int t = selected_index();
  const bool one = t >= 0;
  lock_->setEnabled(one);
  table_->setEnabled(one);
  insert_->setEnabled(one);
  delete_->setEnabled(one);
  if (!one) {
    metrics_->setText(project.tunnels.empty() ? tr("No tunnels (Analysis ▸ Find Tunnels)")
                                              : tr("%1 tunnels").arg(project.tunnels.size()));
    table_->setRowCount(0);
    lock_->setChecked(false);
    filling_ = false;
    return;
  }
  const Tunnel& tunnel = project.tunnels[static_cast<std::size_t>(t)];
  metrics_->setText(tunnel_metrics_text(tunnel));
  lock_->setChecked(tunnel.locked);
  const int current = table_->currentRow();
  table_->setRowCount(static_cast<int>(tunnel.knots.size()));
  for (std::size_t k = 0; k < tunnel.knots.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      auto* item = table_->item(static_cast<int>(k), c);
      if (item == nullptr) {
        item = new QTableWidgetItem;
        table_->setItem(static_cast<int>(k), c, item);
      }
      item->setText(QString::number(tunnel.knots[k][static_cast<std::size_t>(c)] * 1e3, 'f', 3));
      item->setFlags(tunnel.locked
                         ? (Qt::ItemIsSelectable | Qt::ItemIsEnabled)
                         : (Qt::ItemIsSelectable | Qt::ItemIsEnabled | Qt::ItemIsEditable));
    }
  }
  if (current >= 0 && current < table_->rowCount()) {
    table_->selectRow(current);
  }
  filling_ = false;
}

int TunnelPanel::selected_id() const {
  return choice_->currentData().isValid() ? choice_->currentData().toInt() : -1;
}

void TunnelPanel::select(int tunnel_id) {
  const int at = choice_->findData(tunnel_id);
  if (at >= 0) {
    choice_->setCurrentIndex(at);
  }
}

int TunnelPanel::selected_index() const {
  if (project_ == nullptr) {
    return -1;
  }
  const int id = selected_id();
  for (std::size_t t = 0; t < project_->tunnels.size(); ++t) {
    if (project_->tunnels[t].id == id) {
      return static_cast<int>(t);
    }
  }
  return -1;
}

}  // namespace burrow::ui
