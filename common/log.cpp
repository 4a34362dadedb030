#include "common/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace sp {
namespace {
// Logs go to stderr so that stdout stays clean for results.
spdlog::logger& logger() {
  static auto instance = [] {
    auto l = spdlog::stderr_color_mt("sp");
    l->set_pattern("[%^%l%$] %v");
    return l;
  }();
  return *instance;
}
}  // namespace

void set_log_level(LogLevel level) {
  static constexpr spdlog::level::level_enum map[] = {spdlog::level::debug, spdlog::level::info,
                                                      spdlog::level::warn, spdlog::level::err,
                                                      spdlog::level::off};
  logger().set_level(map[static_cast<int>(level)]);
}
void log_debug(std::string_view m) { logger().debug("{}", m); }
void log_info(std::string_view m) { logger().info("{}", m); }
void log_warn(std::string_view m) { logger().warn("{}", m); }
void log_error(std::string_view m) { logger().error("{}", m); }

}  // namespace sp
