#pragma once
// Analysis ▸ Parameters…: every parameter of every stage in a form, one tab per stage, with
// its unit, its description and default as a tooltip, and its bounds enforced
// (visit_parameters is the one list of them, shared with the TOML files). The result is
// validated before it is accepted; MainWindow applies it as one undoable edit.

#include <QDialog>
#include <QString>
#include <functional>
#include <vector>

#include "burrow/params/parameters.h"

class QLabel;
class QTabWidget;

namespace burrow::ui {

class ParametersDialog : public QDialog {
  Q_OBJECT
 public:
  explicit ParametersDialog(const Parameters& parameters, QWidget* parent = nullptr);
  /// The parameters as the form shows them (validated when the dialog was accepted).
  [[nodiscard]] Parameters parameters() const;
  /// Shows the tab of `stage` ("segmentation", "dem", …) first.
  void show_stage(const QString& stage);
  /// Puts `parameters` into the form.
  void show_parameters(const Parameters& parameters);

 private:
  void accept() override;

  QTabWidget* tabs_{nullptr};
  QLabel* error_{nullptr};
  /// Per parameter, in visit order: write the form's value into a Parameters, read one in.
  std::vector<std::function<void(Parameters&)>> store_;
  std::vector<std::function<void(const Parameters&)>> load_;
};

}  // namespace burrow::ui
