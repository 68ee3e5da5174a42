#include "Source.h"

#include "FolderSource.h"
#include "IgtlServerSource.h"
#include "InputError.h"
#include "ReplaySource.h"

#include <cmath>
#include <sstream>

namespace neuroglow
{

const char* LogLevelName(LogLevel level)
{
  switch (level)
  {
    case LogLevel::Info: return "info";
    case LogLevel::Warning: return "warning";
    case LogLevel::Error: return "error";
  }
  return "?";
}

void ThreadedSource::Start(VolumeSink& sink)
{
  if (this->Worker.joinable())
  {
    return; // started already
  }
  this->Prepare();
  this->Running = true;
  this->Worker = std::thread([this, &sink] { this->Run(sink); });
}

void ThreadedSource::Stop()
{
  this->Running = false;
  if (this->Worker.joinable())
  {
    this->Worker.join();
    this->Finish();
  }
}

SourceUri SourceUri::Parse(const std::string& uri)
{
  SourceUri parsed;
  const auto colon = uri.find(':');
  if (colon == std::string::npos || colon == 0)
  {
    throw InputError("source '" + uri + "': expected replay:PATH, folder:DIR or igtl://HOST:PORT");
  }
  parsed.scheme = uri.substr(0, colon);
  std::string rest = uri.substr(colon + 1);
  if (parsed.scheme == "igtl")
  {
    if (rest.rfind("//", 0) != 0)
    {
      throw InputError("source '" + uri + "': expected igtl://HOST:PORT");
    }
    rest = rest.substr(2);
  }
  else if (parsed.scheme != "replay" && parsed.scheme != "folder")
  {
    throw InputError("source '" + uri + "': unknown kind '" + parsed.scheme + "' (replay:, folder: or igtl://)");
  }
  const auto question = rest.find('?');
  parsed.target = rest.substr(0, question);
  if (parsed.target.empty() && parsed.scheme != "igtl") // igtl:// alone: 127.0.0.1:18944
  {
    throw InputError("source '" + uri + "': nothing after '" + parsed.scheme + ":'");
  }
  if (question != std::string::npos)
  {
    std::stringstream query(rest.substr(question + 1));
    std::string pair;
    while (std::getline(query, pair, '&'))
    {
      const auto equals = pair.find('=');
      if (equals == std::string::npos || equals == 0)
      {
        throw InputError("source '" + uri + "': option '" + pair + "' is not KEY=VALUE");
      }
      parsed.options[pair.substr(0, equals)] = pair.substr(equals + 1);
    }
  }
  return parsed;
}

double SourceUri::Number(const std::string& key, double fallback) const
{
  const auto it = this->options.find(key);
  if (it == this->options.end())
  {
    return fallback;
  }
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != '\0' || !std::isfinite(v))
  {
    throw InputError(this->scheme + ":" + this->target + ": option " + key + "='" + it->second + "' is not a number");
  }
  return v;
}

void SourceUri::RequireOnly(std::initializer_list<const char*> known) const
{
  for (const auto& [key, value] : this->options)
  {
    bool found = false;
    std::string list;
    for (const char* k : known)
    {
      found = found || key == k;
      list += (list.empty() ? "" : ", ") + std::string(k);
    }
    if (!found)
    {
      throw InputError(this->scheme + ":" + this->target + ": unknown option '" + key + "' (known: " + list + ")");
    }
  }
}

std::unique_ptr<Source> OpenSource(const std::string& uri)
{
  const SourceUri parsed = SourceUri::Parse(uri);
  if (parsed.scheme == "replay")
  {
    return std::make_unique<ReplaySource>(parsed);
  }
  if (parsed.scheme == "folder")
  {
    return std::make_unique<FolderSource>(parsed);
  }
  return std::make_unique<IgtlServerSource>(parsed);
}

} // namespace neuroglow
