#pragma once
// Minimal logging front: keeps spdlog out of every header.
#include <string_view>

namespace sp {

enum class LogLevel { debug, info, warn, error, off };

void set_log_level(LogLevel level);
void log_debug(std::string_view message);
void log_info(std::string_view message);
void log_warn(std::string_view message);
void log_error(std::string_view message);

}  // namespace sp
