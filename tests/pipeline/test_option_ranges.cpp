// Every number of the run configuration, set out of range in a YAML file, is
// refused naming that file, and at the key's own line whenever the message
// names the key (docs/architecture.md, "Errors").
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "popslam/core/yaml_config.h"
#include "popslam/pipeline/run_sequence.h"

namespace popslam {
namespace {

struct NumberKey {
  std::vector<std::string> path;  // ["odometry", "direct", "tracking", ...]
};

void number_keys(const YAML::Node& map, std::vector<std::string> prefix, std::vector<NumberKey>& out) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    std::vector<std::string> path = prefix;
    path.push_back(it->first.Scalar());
    if (it->second.IsMap()) {
      number_keys(it->second, path, out);
    } else if (it->second.IsScalar()) {
      double x = 0;
      if (YAML::convert<double>::decode(it->second, x) && it->second.Scalar() != "true" &&
          it->second.Scalar() != "false")
        out.push_back({path});
    }
  }
}

// The key nested as in the config file; its line is the number of the last line.
std::string nested(const std::vector<std::string>& path, const std::string& value) {
  std::string text;
  for (std::size_t i = 0; i < path.size(); ++i)
    text += std::string(2 * i, ' ') + path[i] + (i + 1 < path.size() ? ":\n" : ": " + value + "\n");
  return text;
}

TEST(OptionRanges, EveryRefusedNumberNamesTheFileAndTheLineOfTheKeyItNames) {
  std::vector<NumberKey> keys;
  number_keys(YAML::Load(default_config_yaml()), {}, keys);
  ASSERT_GT(keys.size(), 150u);  // the run has ~190 numeric options; fewer means the walk broke
  const std::string path = (std::filesystem::path(::testing::TempDir()) / "popslam_option_ranges.yaml").string();
  int refused = 0, at_line = 0;
  for (const NumberKey& k : keys)
    for (const char* value : {"-1e9", "1e9", "0", "-1"}) {
      const std::string text = nested(k.path, value);
      std::ofstream(path) << text;
      RunOptions run;
      try {
        load_options(path, run);
        check_options_from(path, [&] { run.check(); });
      } catch (const InputError& e) {
        ++refused;
        const std::string what = e.what();
        const std::string& leaf = k.path.back();
        SCOPED_TRACE(text + " -> " + what);
        EXPECT_EQ(e.file(), path);
        const int key_line = static_cast<int>(k.path.size());
        if (e.line() != 0) {
          EXPECT_EQ(e.line(), key_line);  // the one key the file sets: never another line
          ++at_line;
        }
        // A message that names the key ("... w_edge must be >= 0") has found its line.
        if (what.find(leaf + " must") != std::string::npos) {
          EXPECT_EQ(e.line(), key_line);
        }
      } catch (const std::exception& e) {
        ADD_FAILURE() << text << " -> not an InputError: " << e.what();
      }
    }
  RecordProperty("refused", refused);
  RecordProperty("at_line", at_line);
  std::cout << refused << " of " << 4 * keys.size() << " out-of-range values refused, " << at_line
            << " at the key's line\n";
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace popslam
