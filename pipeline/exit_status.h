// The exit statuses of interface.md ("Failure"), shared by the radsim and
// radsim-bench programs: 0 success, 1 anything else, 2 bad input or command
// line, 3 a limit (memory, iterations), 128 + signal after SIGINT/SIGTERM.
#pragma once
#include <functional>
#include <string>

namespace radsim {

// SIGINT and SIGTERM request a cooperative stop (core/error.h, check_stop).
void install_stop_handlers();

// Runs `body` and maps what it throws to an exit status, with the one-line
// message on stderr. `program` prefixes the messages ("radsim").
int run_with_exit_status(const char* program, const std::function<int()>& body);

// "2G", "512M", "1e9", "100000K" -> bytes; negative when it is not a size.
double parse_bytes(const std::string& s);
// MemAvailable of /proc/meminfo in bytes (0 when unknown).
double available_memory();

}  // namespace radsim
