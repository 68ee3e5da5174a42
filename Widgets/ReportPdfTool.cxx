// neuroglow-report-pdf REPORT.html OUT.pdf: the session report (neuroglow report) as a PDF,
// through Qt's PDF writer (ReportPdfWriter); no display needed (Qt's offscreen platform).
#include "ReportPdfWriter.h"

#include <QFile>
#include <QGuiApplication>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

int main(int argc, char** argv)
{
  if (argc != 3)
  {
    std::fprintf(stderr, "usage: neuroglow-report-pdf REPORT.html OUT.pdf\n");
    return 2;
  }
  if (!std::getenv("QT_QPA_PLATFORM"))
  {
    setenv("QT_QPA_PLATFORM", "offscreen", 1); // fonts and painting without an X display
  }
  QGuiApplication app(argc, argv);
  QFile in(QString::fromLocal8Bit(argv[1]));
  if (!in.open(QIODevice::ReadOnly))
  {
    std::fprintf(stderr, "neuroglow-report-pdf: cannot read %s\n", argv[1]);
    return 2;
  }
  try
  {
    const int pages = ReportPdfWriter::Write(QString::fromUtf8(in.readAll()), QString::fromLocal8Bit(argv[2]));
    std::printf("{\"pdf\": \"%s\", \"pages\": %d}\n", argv[2], pages);
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "neuroglow-report-pdf: %s\n", e.what());
    return 2;
  }
  return 0;
}
