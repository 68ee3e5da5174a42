#pragma once
// A top-level window on a chosen screen (the subject's display in the scanner, a study
// participant's monitor), full screen or not.

class QWidget;

namespace neuroglow
{
/// Shows `window` on screen `screen` (0-based; the primary one when there is no such screen),
/// covering it whole when `fullScreen`, also without a window manager (Xvfb, a kiosk X server).
void ShowOnScreen(QWidget* window, int screen, bool fullScreen);
} // namespace neuroglow
