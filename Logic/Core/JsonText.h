#pragma once
// JSON text of values that carry outside data (file names, DICOM and IGTL strings, messages
// quoting them): bytes that are not UTF-8 become U+FFFD instead of an exception. A file name
// with a stray byte must not cost a recorded volume its log line, nor stop a source's thread.

#include <nlohmann/json.hpp>

#include <string>

namespace neuroglow
{

/// `value` as JSON text (one line, or indented by `indent` spaces).
inline std::string ToJsonText(const nlohmann::json& value, int indent = -1)
{
  return value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

} // namespace neuroglow
