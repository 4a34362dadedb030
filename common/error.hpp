#pragma once
// One exception type for bad input and misuse; apps catch it, print it and exit non-zero.
#include <stdexcept>
#include <string>

namespace sp {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace sp
