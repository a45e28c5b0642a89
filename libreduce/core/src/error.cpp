#include "damprig/core/error.hpp"

namespace damprig::detail {

void throw_check_failure(const char* condition,
                         const std::string& message,
                         const char* file,
                         int line) {
  throw std::logic_error(
      ::damprig::detail::message(file, ":", line, ": check failed: ", condition, ": ", message));
}

}  // namespace damprig::detail
