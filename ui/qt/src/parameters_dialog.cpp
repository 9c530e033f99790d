#include "burrow/ui/parameters_dialog.h"

#include <QCheckBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QMap>
#include <QPushButton>
#include <QScrollArea>
#include <QSpinBox>
#include <QTabWidget>
#include <QVBoxLayout>
#include <cmath>
#include <limits>
#include <type_traits>

#include "burrow/error.h"
#include "burrow/params/parameters_io.h"

namespace burrow::ui {

namespace {

// Spin boxes need finite bounds.
double finite(double bound, double fallback) {
  return std::isfinite(bound) ? bound : fallback;
}

// The field of `key` in `p`, found by walking the same visit as the form.
template <typename T>
T* field_of(Parameters& p, std::string_view key) {
  T* found = nullptr;
  visit_parameters(p, [&](const ParameterSpec& spec, auto& field) {
    using F = std::remove_reference_t<decltype(field)>;
    if constexpr (std::is_same_v<F, T>) {
      if (spec.key == key) {
        found = &field;
      }
    }
  });
  return found;
}

}  // namespace

ParametersDialog::ParametersDialog(const Parameters& parameters, QWidget* parent)
    : QDialog(parent) {
  setWindowTitle(tr("Parameters"));
  setObjectName("parametersDialog");
  resize(620, 560);
  auto* column = new QVBoxLayout(this);
  tabs_ = new QTabWidget(this);
  column->addWidget(tabs_, 1);
  QMap<QString, QFormLayout*> forms;
  const Parameters defaults;
  Parameters shown = parameters;
  visit_parameters(shown, [&](const ParameterSpec& spec, auto& field) {
    using F = std::remove_cvref_t<decltype(field)>;
    const QString key = QString::fromUtf8(spec.key.data(), static_cast<int>(spec.key.size()));
    const int dot = key.indexOf('.');
    const QString stage = dot < 0 ? tr("general") : key.left(dot);
    const QString name = dot < 0 ? key : key.mid(dot + 1);
    if (!forms.contains(stage)) {
      auto* scroll = new QScrollArea(tabs_);
      auto* page = new QWidget(scroll);
      auto* form = new QFormLayout(page);
      scroll->setWidget(page);
      scroll->setWidgetResizable(true);
      tabs_->addTab(scroll, stage);
      forms.insert(stage, form);
    }
    QFormLayout* form = forms.value(stage);
    const std::string key_text(spec.key);
    const QString unit = QString::fromUtf8(spec.unit.data(), static_cast<int>(spec.unit.size()));
    Parameters copy = defaults;
    const QString tip =
        QString::fromUtf8(spec.description.data(), static_cast<int>(spec.description.size())) +
        tr(" (default %1)").arg([&] {
          if constexpr (std::is_same_v<F, bool>) {
            return QString(*field_of<bool>(copy, spec.key) ? "true" : "false");
          } else {
            return QString::number(static_cast<double>(*field_of<F>(copy, spec.key)), 'g', 8);
          }
        }());
    QWidget* editor = nullptr;
    if constexpr (std::is_same_v<F, bool>) {
      auto* box = new QCheckBox(form->parentWidget());
      store_.push_back(
          [box, key_text](Parameters& p) { *field_of<bool>(p, key_text) = box->isChecked(); });
      load_.push_back([box, key_text](const Parameters& p) {
        Parameters q = p;
        box->setChecked(*field_of<bool>(q, key_text));
      });
      editor = box;
    } else if constexpr (std::is_integral_v<F>) {
      auto* box = new QSpinBox(form->parentWidget());
      box->setRange(static_cast<int>(std::max(finite(spec.min, -2e9), -2e9)),
                    static_cast<int>(std::min(finite(spec.max, 2e9), 2e9)));
      store_.push_back([box, key_text](Parameters& p) {
        *field_of<F>(p, key_text) = static_cast<F>(box->value());
      });
      load_.push_back([box, key_text](const Parameters& p) {
        Parameters q = p;
        box->setValue(static_cast<int>(*field_of<F>(q, key_text)));
      });
      editor = box;
    } else {
      auto* box = new QDoubleSpinBox(form->parentWidget());
      box->setDecimals(6);
      box->setRange(finite(spec.min, -1e12), finite(spec.max, 1e12));
      box->setSingleStep(0.1);
      store_.push_back(
          [box, key_text](Parameters& p) { *field_of<double>(p, key_text) = box->value(); });
      load_.push_back([box, key_text](const Parameters& p) {
        Parameters q = p;
        box->setValue(*field_of<double>(q, key_text));
      });
      editor = box;
    }
    editor->setToolTip(tip);
    editor->setObjectName(key);
    auto* label = new QLabel(unit == "1" ? name : QStringLiteral("%1 (%2)").arg(name, unit),
                             form->parentWidget());
    label->setToolTip(tip);
    form->addRow(label, editor);
  });
  error_ = new QLabel(this);
  error_->setObjectName("parametersError");
  error_->setWordWrap(true);
  error_->setStyleSheet("color: #b00020");
  column->addWidget(error_);
  auto* buttons = new QDialogButtonBox(
      QDialogButtonBox::Ok | QDialogButtonBox::Cancel | QDialogButtonBox::RestoreDefaults, this);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(buttons->button(QDialogButtonBox::RestoreDefaults), &QPushButton::clicked, this,
          [this] { show_parameters(Parameters{}); });
  column->addWidget(buttons);
  show_parameters(parameters);
}

void ParametersDialog::show_parameters(const Parameters& parameters) {
  for (const auto& load : load_) {
    load(parameters);
  }
  error_->clear();
}

Parameters ParametersDialog::parameters() const {
  Parameters p;
  for (const auto& store : store_) {
    store(p);
  }
  return p;
}

void ParametersDialog::show_stage(const QString& stage) {
  for (int k = 0; k < tabs_->count(); ++k) {
    if (tabs_->tabText(k) == stage) {
      tabs_->setCurrentIndex(k);
    }
  }
}

void ParametersDialog::accept() {
  try {
    validate(parameters());
  } catch (const Error& e) {
    error_->setText(QString::fromStdString(e.what()));
    return;
  }
  QDialog::accept();
}

}  // namespace burrow::ui
