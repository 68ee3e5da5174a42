#pragma once
// Pictures inside the one-file report: PNG bytes (VTK's writer, in memory) as base64 data: URIs.

#include "SliceMosaic.h"

#include <cstdint>
#include <string>
#include <vector>

namespace neuroglow
{

/// The image (RGB, rows from the top) as PNG file bytes.
std::vector<std::uint8_t> EncodePng(const MosaicImage& image);

/// RFC 4648 base64 of `bytes` (with = padding, no line breaks).
std::string Base64(const std::vector<std::uint8_t>& bytes);

} // namespace neuroglow
