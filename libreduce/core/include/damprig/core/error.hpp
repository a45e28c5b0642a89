// Errors shared by every damprig library.
//
// damprig keeps three channels apart (STYLE.md, point 9):
//   - a broken precondition, i.e. a bug in the caller, throws std::logic_error through
//   DAMPRIG_CHECK,
//     which stays on in release builds;
//   - bad input or environment (missing file or channel, wrong units, invalid configuration) throws
//     damprig::Error, whose message names the file, the quantity, its value and unit;
//   - a numerical outcome (a fit that did not converge, a decay too short) is never an exception:
//   it is
//     a status in the result struct of the function concerned.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace damprig {

// Bad input or environment. The message is complete and meant for the user as it is.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
[[noreturn]] void throw_check_failure(const char* condition,
                                      const std::string& message,
                                      const char* file,
                                      int line);

// Streams any number of values into one string: message("value ", x, " m").
template <typename... Parts>
std::string message(const Parts&... parts) {
  std::ostringstream out;
  out.precision(10);
  (out << ... << parts);
  return out.str();
}
}  // namespace detail

}  // namespace damprig

// Precondition check that stays on in release builds; throws std::logic_error.
#define DAMPRIG_CHECK(condition, ...)                                               \
  do {                                                                              \
    if (!(condition)) {                                                             \
      ::damprig::detail::throw_check_failure(                                       \
          #condition, ::damprig::detail::message(__VA_ARGS__), __FILE__, __LINE__); \
    }                                                                               \
  } while (false)
