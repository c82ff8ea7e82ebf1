#pragma once

// What the longmapd end-to-end tests share: child processes with their output in files, the
// tests' own iox-roudi, and the two simulated sessions they replay (rendered once per build tree).

#include <sys/types.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace longmap::daemon_testing {

// The built binaries (LONGMAP_BIN_DIR, set by ctest).
std::string BinDir();
std::string ReadFile(const std::string& path);
// The last line of `out` that is a JSON object (null when there is none).
nlohmann::json LastJsonLine(const std::string& out);

// A child process with its stdout and stderr in files.
struct Child {
  pid_t pid = -1;
  std::string out_path;
  std::string err_path;

  // Waits up to timeout_s; on timeout kills it and returns -1.
  int Wait(double timeout_s);
  std::string out() const { return ReadFile(out_path); }
  std::string err() const { return ReadFile(err_path); }
};

// Runs args[0] (a path) with args, `env` added to the environment ("NAME=value"), stdout and
// stderr to log_prefix.out / .err.
Child Spawn(const std::vector<std::string>& args, const std::vector<std::string>& env,
            const std::string& log_prefix);

// RouDi answers on /tmp/roudi (a stale socket file from a killed one does not).
bool RoudiListening();
// iox-roudi with the daemon's pools (config/roudi.toml), once it listens; pid -1 if it did not
// start (its stderr then says why).
Child StartRoudi(const std::string& log_prefix);
void StopRoudi(Child* roudi);  // SIGTERM: RouDi removes its files

// `longmap sim city --out DIR/city SIM_ARGS`, rendered once per build tree into
// DIR = LONGMAP_TEST_DATA_DIR/name (the simulator is deterministic). Returns DIR (holding
// city/session_00, ...), or "" with the simulator's log in *error.
std::string SimulatedCity(const std::string& name, const std::string& sim_args, std::string* error);
// The daemon tests' two 8 s stereo sessions of one route (--sessions 2 --route shared
// --duration-s 8 --seed 5).
std::string CitySessions(std::string* error);

}  // namespace longmap::daemon_testing
