// Log lines of the nodes (fire_server, uav_agent, base_station) on stderr:
//   2025-01-31T12:00:00.123Z INFO  fire_server: agent 3 is back (tau 120, its status)
// a UTC time stamp to the millisecond, the level, then the message; one write(2) per line so
// that the lines of several threads never interleave. `--log-level debug|info|warn|error` drops
// the lines below that level (default info). Events that tools read are JSON lines
// (runtime/events), not these.
#pragma once

#include <string>

namespace firefleet::cli {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };

// "debug", "info", "warn" or "error"; throws firefleet::Error naming the bad value.
LogLevel ParseLogLevel(const std::string& name);
const char* LogLevelName(LogLevel level);  // "DEBUG", "INFO", "WARN", "ERROR"

void SetLogLevel(LogLevel level);
bool LogEnabled(LogLevel level);

// One line at `level` (printf format, no trailing newline needed).
void Log(LogLevel level, const char* fmt, ...) __attribute__((format(printf, 2, 3)));

// The line Log would write for `message` at `level` now (time stamp, level, message, '\n').
std::string LogLine(LogLevel level, const std::string& message);

}  // namespace firefleet::cli
