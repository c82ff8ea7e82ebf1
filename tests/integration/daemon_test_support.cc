#include "tests/integration/daemon_test_support.h"

#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace longmap::daemon_testing {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string BinDir() {
  const char* dir = std::getenv("LONGMAP_BIN_DIR");
  return dir != nullptr ? dir : "";
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json LastJsonLine(const std::string& out) {
  std::istringstream in(out);
  std::string line;
  std::string last;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '{') last = line;
  }
  return last.empty() ? nlohmann::json() : nlohmann::json::parse(last);
}

int Child::Wait(double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      pid = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  pid = -1;
  return -1;
}

Child Spawn(const std::vector<std::string>& args, const std::vector<std::string>& env,
            const std::string& log_prefix) {
  Child child;
  child.out_path = log_prefix + ".out";
  child.err_path = log_prefix + ".err";
  child.pid = fork();
  if (child.pid == 0) {
    std::freopen(child.out_path.c_str(), "w", stdout);
    std::freopen(child.err_path.c_str(), "w", stderr);
    for (const std::string& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return child;
}

bool RoudiListening() {
  const int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof(a.sun_path), "/tmp/roudi");
  const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0;
  close(fd);
  return ok;
}

Child StartRoudi(const std::string& log_prefix) {
  Child roudi = Spawn({"/usr/bin/iox-roudi", "-c",
                       std::string(LONGMAP_SOURCE_DIR) + "/config/roudi.toml", "-m", "off"},
                      {}, log_prefix);
  for (int i = 0; i < 200 && !RoudiListening(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  if (!RoudiListening()) {
    if (roudi.pid > 0) kill(roudi.pid, SIGKILL);
    roudi.Wait(5.0);
  }
  return roudi;
}

void StopRoudi(Child* roudi) {
  if (roudi == nullptr || roudi->pid <= 0) return;
  kill(roudi->pid, SIGTERM);
  roudi->Wait(10.0);
}

std::string SimulatedCity(const std::string& name, const std::string& sim_args,
                          std::string* error) {
  const fs::path data = fs::path(LONGMAP_TEST_DATA_DIR) / name;
  if (!fs::exists(data / "sim_complete")) {
    fs::remove_all(data);
    fs::create_directories(data);
    const std::string sim = BinDir() + "/longmap sim city --out " + (data / "city").string() + " " +
                            sim_args + " > " + (data / "sim.log").string() + " 2>&1";
    if (std::system(sim.c_str()) != 0) {
      *error = ReadFile((data / "sim.log").string());
      return "";
    }
    std::ofstream(data / "sim_complete") << "ok\n";
  }
  return data.string();
}

std::string CitySessions(std::string* error) {
  return SimulatedCity("daemon_city2_8s", "--sessions 2 --route shared --duration-s 8 --seed 5",
                       error);
}

}  // namespace longmap::daemon_testing
