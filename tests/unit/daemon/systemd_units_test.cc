// `systemd-analyze verify` on both units, failing on any stderr output: an unknown key only warns
// and still exits 0 (ipc.md 3). The units verified are the build tree's copies, whose ExecStart
// points at the built binaries (a missing binary fails verification).

#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace {

struct Output {
  int exit_code = -1;
  std::string err;
};

Output RunShell(const std::string& command) {
  const std::string err_path = (std::filesystem::temp_directory_path() /
                                ("systemd_verify_" + std::to_string(getpid()) + ".err"))
                                   .string();
  Output out;
  const int status = std::system((command + " >/dev/null 2>" + err_path).c_str());
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (std::FILE* f = std::fopen(err_path.c_str(), "r")) {
    char buffer[4096];
    size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof(buffer), f)) > 0) out.err.append(buffer, n);
    std::fclose(f);
  }
  std::filesystem::remove(err_path);
  return out;
}

bool HaveSystemdAnalyze() { return std::system("command -v systemd-analyze >/dev/null 2>&1") == 0; }

class SystemdUnitsTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SystemdUnitsTest, VerifiesWithoutAnyWarning) {
  if (!HaveSystemdAnalyze()) GTEST_SKIP() << "systemd-analyze is not installed (Debian: systemd)";
  const std::string dir = LONGMAP_TEST_UNIT_DIR;
  // Both units together: longmapd's Requires/BindsTo name the RouDi unit.
  const Output out = RunShell("cd " + dir + " && systemd-analyze verify ./" + GetParam() +
                              " ./iceoryx-roudi.service");
  EXPECT_EQ(out.exit_code, 0) << out.err;
  EXPECT_EQ(out.err, "") << "systemd-analyze warned";
}

INSTANTIATE_TEST_SUITE_P(Units, SystemdUnitsTest,
                         ::testing::Values("longmapd.service", "iceoryx-roudi.service"));

TEST(SystemdUnitsVerifierTest, AnUnknownKeyIsCaught) {
  if (!HaveSystemdAnalyze()) GTEST_SKIP() << "systemd-analyze is not installed (Debian: systemd)";
  // The check above must be able to fail: a unit with a bogus key warns on stderr.
  const std::string path =
      (std::filesystem::temp_directory_path() / ("bogus_" + std::to_string(getpid()) + ".service"))
          .string();
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("[Service]\nType=simple\nExecStart=/bin/true\nBogusKey=1\n", f);
  std::fclose(f);
  const Output out = RunShell("systemd-analyze verify " + path);
  std::filesystem::remove(path);
  EXPECT_NE(out.err.find("BogusKey"), std::string::npos) << out.err;
}

}  // namespace
