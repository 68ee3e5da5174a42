#include "ReportPdfWriter.h"

#include <QByteArray>
#include <QFile>
#include <QImage>
#include <QPainter>
#include <QPdfWriter>
#include <QRegularExpression>
#include <QSvgRenderer>
#include <QTextDocument>
#include <QUrl>

#include <stdexcept>

namespace
{
// An inline chart drawn to an image at twice its size, so that it prints sharp.
QImage DrawSvg(const QString& svg)
{
  QSvgRenderer renderer(svg.toUtf8());
  if (!renderer.isValid())
  {
    return QImage();
  }
  const QSize size = renderer.defaultSize();
  QImage image(size * 2, QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter painter(&image);
  painter.setRenderHint(QPainter::Antialiasing);
  renderer.render(&painter);
  return image;
}

QString ImageTag(const QString& name, const QSize& size, const QString& id)
{
  return QStringLiteral("<img src=\"%1\" width=\"%2\" height=\"%3\" alt=\"%4\"/>")
    .arg(name)
    .arg(size.width())
    .arg(size.height())
    .arg(id);
}
} // namespace

QString ReportPdfWriter::WithImagesAsResources(const QString& html, QTextDocument& document)
{
  QString out;
  int resource = 0;
  // Charts: <svg ... width="W" height="H">...</svg> (SvgChart writes width and height).
  static const QRegularExpression svgElement(
    QStringLiteral("<svg\\b[^>]*>.*?</svg>"), QRegularExpression::DotMatchesEverythingOption);
  static const QRegularExpression idAttribute(QStringLiteral("\\bid=\"([^\"]*)\""));
  int from = 0;
  for (auto match = svgElement.globalMatch(html); match.hasNext();)
  {
    const QRegularExpressionMatch m = match.next();
    out += html.mid(from, m.capturedStart() - from);
    from = m.capturedEnd();
    const QImage chart = DrawSvg(m.captured());
    const QString name = QStringLiteral("report-chart-%1").arg(resource++);
    document.addResource(QTextDocument::ImageResource, QUrl(name), chart);
    out += ImageTag(name, chart.size() / 2, idAttribute.match(m.captured()).captured(1));
  }
  out += html.mid(from);
  // Pictures: src="data:image/png;base64,..." (QTextDocument may not decode data: URIs itself).
  static const QRegularExpression dataUri(QStringLiteral("src=\"data:image/[a-z]+;base64,([A-Za-z0-9+/=]*)\""));
  QString result;
  from = 0;
  for (auto match = dataUri.globalMatch(out); match.hasNext();)
  {
    const QRegularExpressionMatch m = match.next();
    result += out.mid(from, m.capturedStart() - from);
    from = m.capturedEnd();
    const QString name = QStringLiteral("report-picture-%1").arg(resource++);
    document.addResource(
      QTextDocument::ImageResource, QUrl(name), QImage::fromData(QByteArray::fromBase64(m.captured(1).toLatin1())));
    result += QStringLiteral("src=\"%1\"").arg(name);
  }
  return result + out.mid(from);
}

int ReportPdfWriter::Write(const QString& html, const QString& pdfPath)
{
  {
    QFile out(pdfPath); // QPdfWriter says nothing when it cannot write: ask first
    if (!out.open(QIODevice::WriteOnly))
    {
      throw std::runtime_error("cannot write " + pdfPath.toStdString() + ": " + out.errorString().toStdString());
    }
  }
  QPdfWriter pdf(pdfPath);
  pdf.setPageSize(QPageSize(QPageSize::A4));
  pdf.setPageMargins(QMarginsF(15, 15, 15, 15), QPageLayout::Millimeter);
  pdf.setResolution(150); // dots per inch: the pictures' pixels at a readable size
  pdf.setTitle(QStringLiteral("NeuroGlow session report"));
  pdf.setCreator(QStringLiteral("NeuroGlow"));
  QTextDocument document;
  document.setHtml(WithImagesAsResources(html, document));
  document.setPageSize(pdf.pageLayout().paintRectPixels(pdf.resolution()).size());
  document.print(&pdf);
  return document.pageCount();
}
