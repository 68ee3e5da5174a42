#pragma once
// A line edit with a browse button beside it, as every path field of the operator's panels
// has: the button asks for a folder (empty filter) or a file of the filter's kinds. Qt only.

#include <QString>

#include <functional>
#include <utility>

class QLineEdit;
class QWidget;

namespace neuroglow
{

// What a browse button asks for: a folder (empty filter), or a file of the filter's kinds.
struct BrowseFor
{
  BrowseFor(
    QString title, QString filter, QString button = "…", int maxWidthPx = 28, std::function<void()> picked = nullptr)
    : title(std::move(title))
    , filter(std::move(filter))
    , button(std::move(button))
    , maxWidthPx(maxWidthPx)
    , picked(std::move(picked))
  {
  }
  QString title, filter;
  QString button;
  int maxWidthPx;               // 0: as wide as its text
  std::function<void()> picked; // after the edit took the pick
};

/// The row holding `edit` and its browse button (object names: the edit's + "Row", + "Browse",
/// stable paths for GUI test scripts).
QWidget* WithBrowse(QLineEdit* edit, const BrowseFor& what, QWidget* parent);

} // namespace neuroglow
