// blendtile shade's refusals: a bad function, stop or option fails the command, naming the flag's
// field, and writes nothing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_util.h"

namespace blendtile {
namespace {

TEST(ShadeCli, RefusesBadFunctionsStopsAndOptionsNamingThem) {
  test::TempDir dir;
  const std::string out = dir.file("out.png"), err = dir.file("err.txt");
  struct Bad {
    std::string flags, field;
  };
  const Bad cases[] = {
      {"--fn granite", "fn"},
      {"--fn ramp --stops 0.5:000000,0.2:ffffff", "stops"},
      {"--fn ramp --stops 0:00000g", "stops"},
      {"--fn normal --stops 0:000000", "stops"},
      {"--fn marble --fn-frequency 0", "frequency"},
      {"--fn marble --fn-frequency 2.5", "frequency"},
      {"--fn ramp --fn-frequency 2", "frequency"},
      {"--fn wood --strength -1", "strength"},
      {"--fn clouds --strength 1", "strength"},
      {"--fn clouds --cover 1.5", "cover"},
      {"--fn marble --softness 0.5", "softness"},
      {"--fn normal --convention metal", "convention"},
      {"--fn ramp --bits 32", "bits"},
  };
  for (const Bad& c : cases) {
    const std::string cmd = std::string(BLENDTILE_CLI_PATH) + " shade --perlin --size 32 " +
                            c.flags + " --width 8 --height 8 -o '" + out + "' 2>'" + err + "'";
    EXPECT_NE(std::system(cmd.c_str()), 0) << c.flags;
    std::ifstream f(err);
    std::stringstream text;
    text << f.rdbuf();
    EXPECT_NE(text.str().find(c.field + ":"), std::string::npos) << c.flags << ": " << text.str();
    EXPECT_FALSE(std::filesystem::exists(out)) << c.flags;
  }
  const std::string good = std::string(BLENDTILE_CLI_PATH) +
                           " shade --perlin --size 32 --fn clouds --cover 0.2 --width 8 "
                           "--height 8 -o '" +
                           out + "'";
  EXPECT_EQ(std::system(good.c_str()), 0);
  EXPECT_TRUE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace blendtile
