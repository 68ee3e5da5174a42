// The subject's thermometer, photographed: filled to the value, the target line, grey when held.
#include "SubjectDisplay.h"

#include <QApplication>
#include <QTest>

#include <gtest/gtest.h>

namespace neuroglow
{

TEST(SubjectDisplay, ThermometerFillsToTheValueWithTheTargetLineAndGreysWhenHeld)
{
  SubjectDisplay display;
  display.resize(600, 400);
  QWidget* view = new QWidget;
  display.SetView(view);
  display.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&display));
  const QRect wholeView = view->geometry();
  EXPECT_TRUE(display.ThermometerRect().isEmpty());

  FeedbackBar bar;
  bar.low = 0.0;
  bar.high = 4.0;
  bar.value = 1.0; // a quarter full
  bar.target = 3.0;
  display.SetFeedback(bar);
  const QRect t = display.ThermometerRect();
  ASSERT_FALSE(t.isEmpty());
  EXPECT_LT(view->geometry().right(), t.left()); // the view makes room
  EXPECT_LT(view->geometry().width(), wholeView.width());
  const QImage shot = display.grab().toImage();
  const int x = t.center().x();
  const auto yAt = [&](double fraction) { return t.bottom() - static_cast<int>(fraction * t.height()); };
  EXPECT_EQ(shot.pixelColor(x, yAt(0.1)), QColor(255, 160, 0)); // filled
  EXPECT_EQ(shot.pixelColor(x, yAt(0.5)), QColor(40, 40, 40));  // above the value
  EXPECT_EQ(shot.pixelColor(x, yAt(0.75)), QColor(Qt::white));  // the target, 3 of 0..4
  EXPECT_EQ(SubjectDisplay::FillFraction(bar), 0.25);

  bar.value = 3.5;
  bar.held = true;
  display.SetFeedback(bar);
  const QImage held = display.grab().toImage();
  EXPECT_EQ(held.pixelColor(x, yAt(0.5)), QColor(128, 128, 128));
  bar.value = 9.0; // beyond the range: full, not past it
  EXPECT_EQ(SubjectDisplay::FillFraction(bar), 1.0);

  display.SetFeedback(std::nullopt);
  EXPECT_EQ(view->geometry(), wholeView);
}

} // namespace neuroglow
