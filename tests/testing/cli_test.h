#pragma once

// Base fixture of the CLI integration tests: runs the built `longmap` binary (LONGMAP_BIN_DIR,
// set by ctest) in a fresh temporary folder per test and captures exit code, stdout and stderr.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace longmap::testing {

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

  // A path inside this test's temporary folder.
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  // Runs `longmap <args>` (args are passed to the shell as written).
  RunResult Run(const std::string& args) const;
  // The --json contract: the last line of stdout is one JSON object.
  static nlohmann::json LastJsonLine(const std::string& out);

  std::string binary_;
  std::filesystem::path dir_;
};

}  // namespace longmap::testing
