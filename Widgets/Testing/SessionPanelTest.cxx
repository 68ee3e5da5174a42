#include "SessionPanel.h"

#include <gtest/gtest.h>

#include <QApplication>
#include <QLabel>

TEST(SessionPanel, ShowsItsStatusInTheNamedLabel)
{
  neuroglow::SessionPanel panel;
  EXPECT_EQ(panel.objectName(), "NeuroGlowSessionPanel");
  auto* label = panel.findChild<QLabel*>("StatusLabel");
  ASSERT_NE(label, nullptr);
  EXPECT_EQ(label->text(), "No session running");
  panel.SetStatus("12 volumes received");
  EXPECT_EQ(label->text(), "12 volumes received");
  EXPECT_EQ(panel.Status(), "12 volumes received");
}

int main(int argc, char** argv)
{
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
  {
    qputenv("QT_QPA_PLATFORM", "offscreen"); // widgets without a display (ctest, CI)
  }
  QApplication app(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
