// `popslam vocabulary`: trains from a folder of real images, prints its
// counts, writes a file that loads, the same to the byte on a second run;
// bad arguments exit 2 with one message.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_run.h"
#include "popslam/place/vocabulary.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::quote;
using testing::run_cli;

const std::string kIcsl = std::string(POPSLAM_SHARED_DIR) + "/data/icsl_corridor_train";

TEST(CliVocabulary, TrainsDeterministicallyAndReports) {
  if (!fs::exists(kIcsl)) GTEST_SKIP() << "ICSL corridor frames missing";
  const fs::path d = testing::cli_temp_dir();
  // The whole set folder: its 16-bit depth PNGs are skipped with a warning.
  const std::string args = "vocabulary --images " + quote(kIcsl) + " --max-images 12 --k 4 --levels 2 --max-features 200";
  const CliRun a = run_cli(args + " --out " + quote((d / "a.bin").string()));
  ASSERT_EQ(a.code, 0) << a.err;
  const CliRun b = run_cli(args + " --out " + quote((d / "b.bin").string()));
  ASSERT_EQ(b.code, 0) << b.err;
  // 12 files evenly over the 300 sorted paths: 6 depth, 6 colour.
  EXPECT_NE(a.out.find("images: 6\n"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("descriptors: 1200\n"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("words: "), std::string::npos) << a.out;
  EXPECT_NE(a.err.find("skipped 6"), std::string::npos) << a.err;
  EXPECT_EQ(testing::slurp(d / "a.bin"), testing::slurp(d / "b.bin"));
  const Vocabulary v = Vocabulary::load((d / "a.bin").string());
  EXPECT_EQ(v.branching(), 4);
  EXPECT_EQ(v.levels(), 2);
  EXPECT_GT(v.word_count(), 4u);
  EXPECT_LE(v.word_count(), 16u);
}

TEST(CliVocabulary, BadArgumentsExit2) {
  const fs::path d = testing::cli_temp_dir();
  const std::string out = " --out " + quote((d / "v.bin").string());
  const CliRun missing = run_cli("vocabulary --images " + quote((d / "none").string()) + out);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("not a folder of training images"), std::string::npos) << missing.err;
  const CliRun k = run_cli("vocabulary --images " + quote(d.string()) + " --k 1" + out);
  EXPECT_EQ(k.code, 2);
  EXPECT_NE(k.err.find("error: --k: must be in [2, 255] (got 1)"), std::string::npos) << k.err;
  const CliRun empty = run_cli("vocabulary --images " + quote(d.string()) + out);
  EXPECT_EQ(empty.code, 2);
  EXPECT_NE(empty.err.find("no *.png / *.jpg image below"), std::string::npos) << empty.err;
  EXPECT_FALSE(fs::exists(d / "v.bin"));
}

}  // namespace
}  // namespace popslam
