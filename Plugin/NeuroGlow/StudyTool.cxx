// neuroglow-study run DIR --participant P --order slices-first|dvr-first|a,b,c [--screen N]
// [--windowed]: one participant's part of the user study (issue #22) in the study window
// (StudyRun), full screen on screen N. `neuroglow study run` runs this program. The answers
// are in DIR/sub-P/beh/ as they are given; at the end one JSON line says how many there are.
// Bad input is one line on stderr and exit code 2.
#include "InputError.h"
#include "StudyRun.h"

#include <QApplication>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace
{

constexpr const char* Usage = "usage: neuroglow-study run DIR --participant P --order slices-first|dvr-first|a,b,c "
                              "[--screen N] [--windowed] [--presentation-s S]";

// The value after argv[i], or an InputError.
std::string ValueOf(int argc, char** argv, int& i)
{
  if (i + 1 >= argc)
  {
    throw neuroglow::InputError(std::string(argv[i]) + " needs a value (" + Usage + ")");
  }
  return argv[++i];
}

double NumberOf(const std::string& flag, const std::string& text)
{
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(value >= 0.0))
  {
    throw neuroglow::InputError(flag + " '" + text + "' is not a number >= 0");
  }
  return value;
}

neuroglow::StudyRunOptions Parse(int argc, char** argv)
{
  if (argc < 3 || std::strcmp(argv[1], "run") != 0)
  {
    throw neuroglow::InputError(Usage);
  }
  neuroglow::StudyRunOptions options;
  options.studyFolder = argv[2];
  options.order.clear();
  for (int i = 3; i < argc; ++i)
  {
    const std::string flag = argv[i];
    if (flag == "--participant")
    {
      options.participant = ValueOf(argc, argv, i);
    }
    else if (flag == "--order")
    {
      options.order = ValueOf(argc, argv, i);
    }
    else if (flag == "--screen")
    {
      options.screen = static_cast<int>(NumberOf(flag, ValueOf(argc, argv, i)));
    }
    else if (flag == "--presentation-s") // a pilot's shorter time; the study's is the manifest's
    {
      options.presentationS = NumberOf(flag, ValueOf(argc, argv, i));
    }
    else if (flag == "--windowed")
    {
      options.fullScreen = false;
    }
    else
    {
      throw neuroglow::InputError("unknown option '" + flag + "' (" + Usage + ")");
    }
  }
  if (options.participant.empty() || options.order.empty())
  {
    throw neuroglow::InputError(std::string("--participant and --order are required (") + Usage + ")");
  }
  return options;
}

// Qt aborts without a display; say so as the one line of bad input.
void RequireDisplay()
{
  if (!std::getenv("QT_QPA_PLATFORM") && !std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY"))
  {
    throw neuroglow::InputError("no display for the study window (DISPLAY is not set)");
  }
}

} // namespace

int main(int argc, char** argv)
{
  try
  {
    const neuroglow::StudyRunOptions options = Parse(argc, argv); // before Qt: a usage error needs no display
    // The study's own errors first (they need no display); StudyRun reads it again.
    neuroglow::StudyConditionOrder(neuroglow::ReadStudyManifest(options.studyFolder), options.order);
    RequireDisplay();
    QApplication app(argc, argv);
    neuroglow::StudyRun run(options);
    bool complete = false;
    QObject::connect(&run, &neuroglow::StudyRun::Ended, [&](bool c) { complete = c; });
    run.Start();
    app.exec(); // until the window closes: the end screen after the last answer, or a quit
    if (!run.Error().isEmpty())
    {
      std::fprintf(stderr, "neuroglow-study: %s\n", run.Error().toStdString().c_str());
      return 2;
    }
    std::printf("{\"participant\": \"%s\", \"answered\": %d, \"trials\": %d, \"complete\": %s, \"answers\": \"%s\"}\n",
      options.participant.c_str(), run.AnsweredCount(), static_cast<int>(run.Order().size()),
      complete ? "true" : "false", run.LogPath().c_str());
    return 0;
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "neuroglow-study: %s\n", e.what());
    return 2;
  }
}
