// Numbers on the command line (issue #16): NaN, infinity, a sign where none belongs, overflow
// and junk are refused by every numeric option, naming the option, with the usage exit code 2
// and short bounds; and `vergence` alone prints its help and exits 2.
#include "vergence/app/cli_checks.hpp"

#include "cli_support.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

namespace vergence::app {
namespace {

namespace fs = std::filesystem;

std::string check(const CLI::Validator& v, std::string text) {
  return v(text);
}

TEST(CliChecks, FiniteNumberRefusesNanInfinityJunkAndOutOfRange) {
  const auto v = finite_number(0.0, 60.0);
  EXPECT_EQ(check(v, "0"), "");
  EXPECT_EQ(check(v, "60"), "");
  EXPECT_EQ(check(v, "2.5e1"), "");
  for (const char* bad :
       {"nan", "NaN", "inf", "-inf", "infinity", "60.0001", "-1", "", "1x", "1e999"}) {
    const std::string e = check(v, bad);
    EXPECT_NE(e, "") << "accepted '" << bad << "'";
    EXPECT_NE(e.find("in [0, 60]"), std::string::npos) << e;
  }
}

TEST(CliChecks, PositiveAndNonNegative) {
  EXPECT_EQ(check(positive_number(), "0.001"), "");
  EXPECT_NE(check(positive_number(), "0"), "");
  EXPECT_NE(check(positive_number(), "nan"), "");
  EXPECT_EQ(check(non_negative_number(), "0"), "");
  EXPECT_NE(check(non_negative_number(), "-0.5"), "");
  EXPECT_NE(check(non_negative_number(), "inf"), "");
  EXPECT_NE(check(non_negative_number(), "-1").find("a finite number >=0"), std::string::npos);
}

TEST(CliChecks, UnsignedIntegerRefusesSignsOverflowAndExponents) {
  const auto any = unsigned_integer();
  EXPECT_EQ(check(any, "0"), "");
  EXPECT_EQ(check(any, "18446744073709551615"), "");
  for (const char* bad :
       {"-1", "+1", "18446744073709551616", "99999999999999999999999", "1e3", "1.0", "0x10", ""})
    EXPECT_NE(check(any, bad), "") << "accepted '" << bad << "'";
  const auto node = unsigned_integer(1, 126);
  EXPECT_NE(check(node, "0"), "");
  EXPECT_NE(check(node, "127"), "");
  EXPECT_EQ(check(node, "126"), "");
}

#ifdef VERGENCE_EXE
class CliNumbers : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vergence-cli-numbers-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  testing::CliResult vergence(const std::string& args) {
    return testing::run_cli(VERGENCE_EXE, args, dir_);
  }
  fs::path dir_;
};

TEST_F(CliNumbers, BadNumbersAreRefusedBeforeAnythingRunsNamingTheOption) {
  struct Case {
    const char* args;
    const char* option;
  };
  const Case cases[] = {
      {"run --scenario corridor-round-trip --seed -1", "--seed"},
      {"run --scenario corridor-round-trip --seed 18446744073709551616", "--seed"},
      {"run --scenario corridor-round-trip --duration nan", "--duration"},
      {"run --scenario corridor-round-trip --duration inf", "--duration"},
      {"run --scenario corridor-round-trip --duration -3", "--duration"},
      {"head status --serial /dev/null --timeout nan", "--timeout"},
      {"head status --serial /dev/null --node 127", "--node"},
      {"head params get 70000 --serial /dev/null", "id"},
      {"merge /etc/hostname /etc/hostname --seed -1", "--seed"},
  };
  for (const auto& c : cases) {
    const auto r = vergence(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.option), std::string::npos) << c.args << "\n" << r.err;
    // Bounds are printed short, never as a double's 300 digits.
    EXPECT_LT(r.err.size(), 400U) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(fs::path{"run-corridor-round-trip"} / "metrics.json")) << c.args;
  }
}

TEST_F(CliNumbers, VergenceAlonePrintsItsHelpAndTheUsageCode) {
  const auto r = vergence("");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("Subcommands:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("run"), std::string::npos) << r.err;
  const auto help = vergence("--help");
  EXPECT_EQ(help.exit_code, 0);
  const auto unknown = vergence("no-such-command");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.err;
}
#endif

}  // namespace
}  // namespace vergence::app
