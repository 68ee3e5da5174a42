#include "ScreenPlacement.h"

#include <QGuiApplication>
#include <QScreen>
#include <QWidget>
#include <QWindow>

namespace neuroglow
{
void ShowOnScreen(QWidget* window, int screen, bool fullScreen)
{
  const auto screens = QGuiApplication::screens();
  QScreen* target = screen >= 0 && screen < screens.size() ? screens[screen] : QGuiApplication::primaryScreen();
  window->show(); // a native window exists from here, so that it can be moved to its screen
  if (target && window->windowHandle())
  {
    window->windowHandle()->setScreen(target);
    window->move(target->geometry().topLeft());
  }
  if (fullScreen)
  {
    window->showFullScreen();
    if (target)
    {
      window->setGeometry(target->geometry()); // without a window manager nobody else sizes it
    }
  }
  else
  {
    window->showNormal();
  }
  window->raise();
}
} // namespace neuroglow
