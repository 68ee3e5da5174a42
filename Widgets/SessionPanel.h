#pragma once
// The "Real-time fMRI" operator panel (Qt only, no ParaView): the place where the live
// session is steered. In this release it shows the session state; the controls for source,
// paradigm and start/stop arrive with the live session.

#include <QWidget>

class QLabel;

namespace neuroglow
{

class SessionPanel : public QWidget
{
  Q_OBJECT

public:
  explicit SessionPanel(QWidget* parent = nullptr);
  ~SessionPanel() override;

  SessionPanel(const SessionPanel&) = delete;
  SessionPanel& operator=(const SessionPanel&) = delete;

  /// One line describing the session state, e.g. "No session running".
  void SetStatus(const QString& status);
  QString Status() const;

private:
  QLabel* StatusLabel; // owned by the Qt parent-child tree
};

} // namespace neuroglow
