#pragma once
// Bad input from outside (a missing, truncated or wrong-kind file, an unknown option value).
// The message is one line a user can act on, naming the item; callers refuse that item only.

#include <stdexcept>
#include <string>

namespace neuroglow
{

class InputError : public std::runtime_error
{
public:
  explicit InputError(const std::string& message)
    : std::runtime_error(message)
  {
  }
};

} // namespace neuroglow
