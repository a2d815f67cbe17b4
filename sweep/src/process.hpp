// Child processes without a shell: posix_spawn with an argv vector, output
// redirected to a log file. No YAML string ever reaches /bin/sh.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace dst::sweep {

// Starts argv[0] (a path, not looked up in PATH unless it has no '/') with stdin
// from /dev/null and stdout+stderr appended to log_path. Returns the pid; throws
// std::runtime_error if it cannot start.
pid_t SpawnLogged(const std::vector<std::string>& argv, const std::string& log_path,
                  const std::string& working_dir = "");

// Runs to completion; returns the exit code (128+signal if killed).
int RunLogged(const std::vector<std::string>& argv, const std::string& log_path);

// Runs and captures stdout (stderr to /dev/null); returns the exit code.
int RunCapture(const std::vector<std::string>& argv, std::string* stdout_text);

// Exit code of a waitpid status: the code, or 128+signal.
int ExitCodeOf(int wait_status);

// The executable of this process (/proc/self/exe resolved), for `dst run`.
std::string SelfExecutable();

}  // namespace dst::sweep
