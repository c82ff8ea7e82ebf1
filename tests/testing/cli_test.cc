#include "tests/testing/cli_test.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "shared/core/atomic_file.h"

namespace longmap::testing {

void CliTest::SetUp() {
  const char* bin_dir = std::getenv("LONGMAP_BIN_DIR");
  ASSERT_NE(bin_dir, nullptr) << "LONGMAP_BIN_DIR must point at the build's bin/";
  binary_ = std::string(bin_dir) + "/longmap";
  ASSERT_TRUE(std::filesystem::exists(binary_)) << binary_;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  dir_ = std::filesystem::temp_directory_path() /
         ("longmap_cli_" + std::to_string(getpid()) + "_" + info->test_suite_name() + "_" +
          info->name());
  std::filesystem::remove_all(dir_);
  std::filesystem::create_directories(dir_);
}

void CliTest::TearDown() { std::filesystem::remove_all(dir_); }

RunResult CliTest::Run(const std::string& args) const {
  const std::string out = Path("stdout.txt");
  const std::string err = Path("stderr.txt");
  const std::string command = "'" + binary_ + "' " + args + " >'" + out + "' 2>'" + err + "'";
  const int status = std::system(command.c_str());
  RunResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = core::ReadFileToString(out).value();
  result.err = core::ReadFileToString(err).value();
  return result;
}

nlohmann::json CliTest::LastJsonLine(const std::string& out) {
  std::string text = out;
  while (!text.empty() && text.back() == '\n') text.pop_back();
  const size_t start = text.rfind('\n');
  return nlohmann::json::parse(start == std::string::npos ? text : text.substr(start + 1));
}

}  // namespace longmap::testing
