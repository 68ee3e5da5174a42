#pragma once
// The session report (Logic/Report's one-file HTML) as a PDF, through Qt's own PDF writer:
// QTextDocument lays the HTML out on A4 pages and QPdfWriter draws them. QTextDocument reads
// HTML 4 and a little CSS but no SVG, so each inline <svg> chart is first drawn to an image by
// QSvgRenderer, and each data: URI image is decoded and handed to the document as a resource:
// the PDF shows the same charts, pictures and tables as the browser.

#include <QString>

class QTextDocument;

class ReportPdfWriter
{
public:
  /// Lays out `html` (the report's text) and writes it to `pdfPath`; returns the pages
  /// written. Throws std::runtime_error with one line when the PDF cannot be written.
  static int Write(const QString& html, const QString& pdfPath);

  /// `html` with every inline <svg>...</svg> and every data: image replaced by an <img> that
  /// names a resource added to `document` (the charts drawn at 2x for print).
  static QString WithImagesAsResources(const QString& html, QTextDocument& document);
};
