#include "BrowseField.h"

#include <QFileDialog>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QPushButton>

#include <utility>

namespace neuroglow
{

QWidget* WithBrowse(QLineEdit* edit, const BrowseFor& what, QWidget* parent)
{
  auto* row = new QWidget(parent);
  row->setObjectName(edit->objectName() + "Row"); // a stable path for GUI test scripts
  auto* layout = new QHBoxLayout(row);
  layout->setContentsMargins(0, 0, 0, 0);
  auto* browse = new QPushButton(what.button, row);
  browse->setObjectName(edit->objectName() + "Browse");
  if (what.maxWidthPx > 0)
  {
    browse->setMaximumWidth(what.maxWidthPx);
  }
  QObject::connect(browse, &QPushButton::clicked, row, [edit, what, row] {
    const QString picked = what.filter.isEmpty()
      ? QFileDialog::getExistingDirectory(row, what.title, edit->text())
      : QFileDialog::getOpenFileName(row, what.title, edit->text(), what.filter);
    if (!picked.isEmpty())
    {
      edit->setText(picked);
      if (what.picked)
      {
        what.picked();
      }
    }
  });
  layout->addWidget(edit, 1);
  layout->addWidget(browse);
  return row;
}

} // namespace neuroglow
