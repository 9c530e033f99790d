#include "burrow/ui/plots_panel.h"

#include "burrow/ui/gui_mailbox.h"

#include <QBarCategoryAxis>
#include <QBarSeries>
#include <QBarSet>
#include <QBuffer>
#include <QChart>
#include <QChartView>
#include <QCoreApplication>
#include <QEventLoop>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QLegend>
#include <QLineSeries>
#include <QLogValueAxis>
#include <QPushButton>
#include <QTabWidget>
#include <QVBoxLayout>
#include <QValueAxis>
#include <algorithm>
#include <cmath>
#include <limits>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"

namespace burrow::ui {

namespace {

QString escape(const QString& text) {
  QString t = text;
  return t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
}

const char* const palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"};

}  // namespace

QString plot_csv(const PlotData& plot) {
  QString csv =
      QStringLiteral("series,%1,%2\n")
          .arg(QString(plot.x_label).replace(',', ';'), QString(plot.y_label).replace(',', ';'));
  for (const PlotSeries& s : plot.series) {
    for (const auto& [x, y] : s.points) {
      csv += QStringLiteral("%1,%2,%3\n")
                 .arg(QString(s.name).replace(',', ';'))
                 .arg(x, 0, 'g', 10)
                 .arg(y, 0, 'g', 10);
    }
  }
  return csv;
}

QString plot_svg(const PlotData& plot, int width, int height) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = 0, y1 = -x0;
  double r0 = 0, r1 = -x0;  // a right axis, for series in other units
  double bar_width = 0;
  for (const PlotSeries& s : plot.series) {
    for (std::size_t k = 0; k < s.points.size(); ++k) {
      const auto& [x, y] = s.points[k];
      if (!std::isfinite(x) || !std::isfinite(y)) {
        continue;
      }
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      (s.right_axis ? r0 : y0) = std::min(s.right_axis ? r0 : y0, y);
      (s.right_axis ? r1 : y1) = std::max(s.right_axis ? r1 : y1, y);
    }
    if (s.bars && s.points.size() > 1) {
      bar_width = s.points[1].first - s.points[0].first;
      x1 += bar_width;
    }
  }
  if (!(x0 < x1)) {
    x0 = 0;
    x1 = 1;
  }
  if (!(y0 < y1)) {
    y1 = y0 + 1;
  }
  if (!(r0 < r1)) {
    r1 = r0 + 1;
  }
  const bool has_right = std::any_of(plot.series.begin(), plot.series.end(),
                                     [](const PlotSeries& s) { return s.right_axis; });
  const double left = 70, right = has_right ? 60 : 20, top = 40, bottom = 50;
  const double w = width - left - right, h = height - top - bottom;
  const auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * w; };
  const auto py = [&](double y) { return top + h - (y - y0) / (y1 - y0) * h; };
  const auto pr = [&](double y) { return top + h - (y - r0) / (r1 - r0) * h; };
  QString svg = QStringLiteral(
                    "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%1\" height=\"%2\" "
                    "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" "
                    "height=\"100%\" fill=\"white\"/>\n<text x=\"%3\" y=\"24\" "
                    "text-anchor=\"middle\" font-size=\"15\">%4</text>\n")
                    .arg(width)
                    .arg(height)
                    .arg(width / 2)
                    .arg(escape(plot.title));
  svg += QStringLiteral(
             "<rect x=\"%1\" y=\"%2\" width=\"%3\" height=\"%4\" fill=\"none\" "
             "stroke=\"#444\"/>\n")
             .arg(left)
             .arg(top)
             .arg(w)
             .arg(h);
  for (int k = 0; k <= 5; ++k) {
    const double x = x0 + (x1 - x0) * k / 5, y = y0 + (y1 - y0) * k / 5;
    svg += QStringLiteral("<text x=\"%1\" y=\"%2\" text-anchor=\"middle\">%3</text>\n")
               .arg(px(x))
               .arg(top + h + 16)
               .arg(x, 0, 'g', 4);
    svg += QStringLiteral("<text x=\"%1\" y=\"%2\" text-anchor=\"end\">%3</text>\n")
               .arg(left - 6)
               .arg(py(y) + 4)
               .arg(y, 0, 'g', 4);
    if (has_right) {
      const double r = r0 + (r1 - r0) * k / 5;
      svg += QStringLiteral("<text x=\"%1\" y=\"%2\">%3</text>\n")
                 .arg(left + w + 6)
                 .arg(pr(r) + 4)
                 .arg(r, 0, 'g', 4);
    }
  }
  svg += QStringLiteral("<text x=\"%1\" y=\"%2\" text-anchor=\"middle\">%3</text>\n")
             .arg(left + w / 2)
             .arg(height - 12)
             .arg(escape(plot.x_label));
  svg += QStringLiteral(
             "<text transform=\"translate(16,%1) rotate(-90)\" "
             "text-anchor=\"middle\">%2</text>\n")
             .arg(top + h / 2)
             .arg(escape(plot.y_label));
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& s = plot.series[k];
    const char* colour = palette[k % 4];
    if (s.bars) {
      const double share = bar_width / static_cast<double>(plot.series.size());
      for (const auto& [x, y] : s.points) {
        const double bx = x + share * static_cast<double>(k);
        svg += QStringLiteral(
                   "<rect x=\"%1\" y=\"%2\" width=\"%3\" height=\"%4\" fill=\"%5\" "
                   "fill-opacity=\"0.8\"/>\n")
                   .arg(px(bx))
                   .arg(py(y))
                   .arg(px(bx + share) - px(bx))
                   .arg(py(y0) - py(y))
                   .arg(colour);
      }
    } else {
      QString points;
      for (const auto& [x, y] : s.points) {
        if (std::isfinite(x) && std::isfinite(y)) {
          points += QStringLiteral("%1,%2 ")
                        .arg(px(x), 0, 'f', 1)
                        .arg(s.right_axis ? pr(y) : py(y), 0, 'f', 1);
        }
      }
      svg += QStringLiteral(
                 "<polyline fill=\"none\" stroke=\"%1\" stroke-width=\"1.5\" "
                 "points=\"%2\"/>\n")
                 .arg(colour, points.trimmed());
    }
    svg += QStringLiteral(
               "<rect x=\"%1\" y=\"%2\" width=\"12\" height=\"12\" fill=\"%3\"/>"
               "<text x=\"%4\" y=\"%5\">%6</text>\n")
               .arg(left + 10)
               .arg(top + 8 + 18 * static_cast<double>(k))
               .arg(colour)
               .arg(left + 28)
               .arg(top + 18 + 18 * static_cast<double>(k))
               .arg(escape(s.name));
  }
  svg += "</svg>\n";
  return svg;
}

PlotsPanel::PlotsPanel(QWidget* parent) : QWidget(parent), mailbox_(new GuiMailbox(this)) {
  setObjectName("plotsPanel");
  auto* column = new QVBoxLayout(this);
  column->setContentsMargins(2, 2, 2, 2);
  tabs_ = new QTabWidget(this);
  tabs_->setObjectName("plotTabs");
  const char* const names[] = {"Along tunnel", "Volumes",  "Simulation",
                               "Forces",       "Live run", "Porosity"};
  for (const char* name : names) {
    auto* view = new QChartView(new QChart, this);
    view->setRenderHint(QPainter::Antialiasing);
    view->setMinimumSize(260, 180);
    views_.push_back(view);
    tabs_->addTab(view, tr(name));
  }
  column->addWidget(tabs_, 1);
  auto* row = new QHBoxLayout;
  auto* save = new QPushButton(tr("Export Plot…"), this);
  save->setToolTip(tr("Save the plot shown as PNG or SVG, or its numbers as CSV"));
  row->addStretch(1);
  row->addWidget(save);
  column->addLayout(row);
  connect(save, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Export plot"), {},
                                                      tr("PNG (*.png);;SVG (*.svg);;CSV (*.csv)"));
    if (!path.isEmpty()) {
      export_plot(static_cast<Plot>(tabs_->currentIndex()), path);
    }
  });
}

void PlotsPanel::clear_live() {
  data_[static_cast<std::size_t>(live)] = {};
  data_[static_cast<std::size_t>(live)].title = tr("No simulation running");
  live_steps_before_ = live_last_steps_ = 0;
  live_frame_ = -1;
  draw(live);
}

void PlotsPanel::add_live_point(const SimulationFrame& f) {
  PlotData& d = data_[static_cast<std::size_t>(live)];
  if (d.series.empty()) {
    d.x_label = tr("steps");
    d.y_label = tr("log10 value");
    d.series = {{tr("log10 kinetic energy (J)"), {}, false},
                {tr("log10 unbalanced force ratio"), {}, false}};
  }
  if (f.frame_index != live_frame_) {
    live_steps_before_ += live_last_steps_;
    live_frame_ = f.frame_index;
  }
  live_last_steps_ = f.steps;
  const auto x = static_cast<double>(live_steps_before_ + f.steps);
  d.series[0].points.emplace_back(
      x, f.kinetic_energy > 0 ? std::log10(f.kinetic_energy) : std::nan(""));
  d.series[1].points.emplace_back(
      x, f.unbalanced_force_ratio > 0 ? std::log10(f.unbalanced_force_ratio) : std::nan(""));
  d.title = tr("Simulating scan %1 · step %2").arg(f.frame_index).arg(f.steps);
  draw(live);
}

PlotsPanel::~PlotsPanel() {
  if (worker_.joinable()) {
    worker_.join();  // its result, queued to this panel, is dropped with it
  }
}

void PlotsPanel::show_project(const std::shared_ptr<const Project>& project, int tunnel_id) {
  PlotInputs inputs{project, project->tunnels, project->parameters, tunnel_id, false};
  const bool same_project = !whole_project_.expired() && !whole_project_.owner_before(project) &&
                            !project.owner_before(whole_project_);
  inputs.tunnels_only = same_project && whole_parameters_ == project->parameters;
  // A request that replaces a waiting one must still draw what that one would have.
  if (pending_ && !pending_->tunnels_only) {
    inputs.tunnels_only = false;
  }
  if (!inputs.tunnels_only) {
    whole_project_ = project;
    whole_parameters_ = project->parameters;
  }
  pending_ = std::move(inputs);
  if (!computing_) {
    start_pending();
  }
}

void PlotsPanel::start_pending() {
  if (worker_.joinable()) {
    worker_.join();  // it has posted its result already: returns at once
  }
  computing_ = true;
  worker_ = std::thread([this, inputs = std::move(*pending_)] {
    ProjectPlots plots;
    bool failed = false;
    try {
      plots = project_plots(inputs);
    } catch (const std::exception& e) {
      PlotData message;
      message.title = tr("Cannot compute the plots: %1").arg(QString::fromStdString(e.what()));
      plots[static_cast<std::size_t>(along_tunnel)] = message;
      failed = true;
    }
    mailbox_->post(
        [this, plots = std::move(plots), failed]() mutable { receive(std::move(plots), failed); });
  });
  pending_.reset();
}

void PlotsPanel::receive(ProjectPlots plots, bool failed) {
  computing_ = false;
  if (failed) {
    whole_project_.reset();  // the next request computes every plot again
  }
  // Drawn even when a newer request waits: during a stream of edits the plots follow.
  for (std::size_t k = 0; k < plots.size(); ++k) {
    if (plots[k]) {
      data_[k] = std::move(*plots[k]);
      draw(static_cast<Plot>(k));
    }
  }
  if (data_[static_cast<std::size_t>(live)].series.empty()) {
    data_[static_cast<std::size_t>(live)].title = tr("No simulation running");
    draw(live);
  }
  if (pending_) {
    start_pending();
  }
}

void PlotsPanel::wait_for_idle() {
  while (computing()) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
  }
}

namespace {

QChart* make_chart(const PlotData& d) {
  auto* chart = new QChart;
  chart->setTitle(d.title);
  chart->legend()->setAlignment(Qt::AlignBottom);
  chart->setMargins(QMargins(4, 4, 4, 4));
  QFont small = chart->titleFont();
  small.setPointSizeF(std::max(7.0, small.pointSizeF() - 1));
  chart->legend()->setFont(small);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  double r0 = x0, r1 = -x0;  // the right axis
  for (const PlotSeries& s : d.series) {
    for (const auto& [x, y] : s.points) {
      if (std::isfinite(x) && std::isfinite(y)) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        (s.right_axis ? r0 : y0) = std::min(s.right_axis ? r0 : y0, y);
        (s.right_axis ? r1 : y1) = std::max(s.right_axis ? r1 : y1, y);
      }
    }
  }
  if (!std::isfinite(x0)) {
    x0 = 0;
    x1 = 1;
  }
  if (!std::isfinite(y0)) {
    y0 = 0;
    y1 = 1;
  }
  if (x1 <= x0) {
    x1 = x0 + 1;
  }
  if (y1 <= y0) {
    y1 = y0 + 1;
  }
  auto* x_axis = new QValueAxis;
  x_axis->setTitleText(d.x_label);
  auto* y_axis = new QValueAxis;
  y_axis->setTitleText(d.y_label);
  chart->addAxis(x_axis, Qt::AlignBottom);
  chart->addAxis(y_axis, Qt::AlignLeft);
  QValueAxis* right_axis = nullptr;
  for (const PlotSeries& s : d.series) {
    if (s.right_axis && right_axis == nullptr) {
      right_axis = new QValueAxis;
      right_axis->setTitleText(s.name);
      right_axis->setTitleFont(small);
      right_axis->setLabelsFont(small);
      chart->addAxis(right_axis, Qt::AlignRight);
      if (!std::isfinite(r0)) {
        r0 = 0;
        r1 = 1;
      } else if (r1 <= r0) {
        r1 = r0 + 1;
      }
      right_axis->setRange(std::min(0.0, r0), r1 + 0.05 * (r1 - r0));
    }
  }
  for (const PlotSeries& s : d.series) {
    // Histograms as step lines, so removed and kept overlay on one value axis.
    auto* line = new QLineSeries;
    line->setName(s.name);
    double width = s.points.size() > 1 ? s.points[1].first - s.points[0].first : 1;
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(y)) {
        continue;
      }
      if (s.bars) {
        line->append(x, y);
        line->append(x + width, y);
      } else {
        line->append(x, y);
      }
    }
    chart->addSeries(line);
    line->attachAxis(x_axis);
    line->attachAxis(s.right_axis && right_axis != nullptr ? right_axis : y_axis);
  }
  x_axis->setRange(
      x0, d.series.empty() || !d.series.front().bars
              ? x1
              : x1 + (d.series.front().points.size() > 1
                          ? d.series.front().points[1].first - d.series.front().points[0].first
                          : 0));
  y_axis->setRange(y0, y1 + 0.05 * (y1 - y0));
  x_axis->setTitleFont(small);
  y_axis->setTitleFont(small);
  x_axis->setLabelsFont(small);
  y_axis->setLabelsFont(small);
  return chart;
}

}  // namespace

void PlotsPanel::draw(Plot plot) {
  QChart* chart = make_chart(data_[static_cast<std::size_t>(plot)]);
  QChart* old = views_[static_cast<std::size_t>(plot)]->chart();
  views_[static_cast<std::size_t>(plot)]->setChart(chart);
  delete old;
}

void PlotsPanel::export_plot(Plot plot, const QString& path) const {
  const PlotData& d = data_[static_cast<std::size_t>(plot)];
  const std::string target = path.toStdString();
  if (path.endsWith(".csv", Qt::CaseInsensitive)) {
    io::write_file_atomically(target, plot_csv(d).toStdString());
  } else if (path.endsWith(".svg", Qt::CaseInsensitive)) {
    io::write_file_atomically(target, plot_svg(d).toStdString());
  } else if (path.endsWith(".png", Qt::CaseInsensitive)) {
    // At a fixed size, whatever the panel's: a figure, not a screenshot.
    QChartView figure(make_chart(d));
    figure.setRenderHint(QPainter::Antialiasing);
    figure.resize(900, 560);
    const QImage image = figure.grab().toImage();
    QByteArray bytes;
    QBuffer buffer(&bytes);
    buffer.open(QIODevice::WriteOnly);
    if (!image.save(&buffer, "PNG")) {
      throw FileError("cannot encode the plot as PNG for '" + target + "'");
    }
    io::write_file_atomically(
        target, std::string(bytes.constData(), static_cast<std::size_t>(bytes.size())));
  } else {
    throw FileError("'" + target + "': expected a .png, .svg or .csv file name");
  }
}

}  // namespace burrow::ui
