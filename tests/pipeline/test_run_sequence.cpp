#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "popslam/core/yaml_config.h"
#include "popslam/pipeline/run_sequence.h"
#include "popslam/segment/onnx_segmenter.h"

using namespace popslam;

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::path(::testing::TempDir()) / name).string();
  std::ofstream(path) << text;
  return path;
}

// Every scalar of the documented defaults with its dotted path (sequence elements: the
// sequence's path).
void leaves(YAML::Node n, const std::string& path, std::vector<std::pair<std::string, YAML::Node>>& out) {
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it)
      leaves(it->second, path.empty() ? it->first.Scalar() : path + "." + it->first.Scalar(), out);
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) leaves(n[i], path, out);
  } else if (n.IsScalar()) {
    out.emplace_back(path, n);
  }
}

bool is_number(const std::string& s) {
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0';
}

}  // namespace

// .inf in place of each number of the default configuration, one at a time: every one is
// refused at its line, the reals by the dotted option name (no option means anything by .inf).
TEST(RunOptions, EveryNumberOfTheDefaultsRefusesInf) {
  int reals = 0, ints = 0;
  const YAML::Node defaults = YAML::Load(default_config_yaml());
  std::vector<std::pair<std::string, YAML::Node>> all;
  leaves(defaults, "", all);
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (!is_number(all[k].second.Scalar())) continue;
    YAML::Node copy = YAML::Clone(defaults);
    std::vector<std::pair<std::string, YAML::Node>> c;
    leaves(copy, "", c);
    const std::string old = c[k].second.Scalar();
    c[k].second = ".inf";
    YAML::Emitter e;
    e << copy;
    const std::string path = write_temp("inf.yaml", e.c_str());
    RunOptions opt;
    try {
      load_options(path, opt);
      ADD_FAILURE() << c[k].first << " accepted .inf";
      continue;
    } catch (const InputError& err) {
      const std::string msg = err.what();
      // The named line is the one holding the .inf.
      std::istringstream text(e.c_str());
      std::string line;
      for (int i = 0; i < err.line(); ++i) std::getline(text, line);
      EXPECT_NE(line.find(".inf"), std::string::npos) << c[k].first << ": " << msg << " at '" << line << "'";
      const std::string leaf = c[k].first.substr(c[k].first.rfind('.') + 1);
      if (msg.find("option '" + c[k].first + "' must be a finite number (got '.inf')") != std::string::npos)
        ++reals;
      else if (msg.find("bad value for '" + leaf + "'") != std::string::npos)
        ++ints;  // an int option: .inf is not an int
      else
        ADD_FAILURE() << c[k].first << ": " << msg;
      // A default written with a decimal point or exponent is a real option.
      if (old.find_first_of(".e") != std::string::npos) {
        EXPECT_NE(msg.find("must be a finite number"), std::string::npos) << c[k].first << ": " << msg;
      }
    }
  }
  // The defaults hold well over a hundred real options and dozens of counts.
  EXPECT_GT(reals, 100);
  EXPECT_GT(ints, 20);
}

// Counts and iteration numbers: the largest accepted value passes check(), one more is refused
// with the option's range; 2e9 (bad_alloc or a run for ever before) is refused too.
TEST(RunOptions, CountsAndIterationsHaveUpperBounds) {
  struct Case {
    const char* key;  // dotted
    int max;
    const char* message;
  };
  const Case cases[] = {
      {"odometry.features.max_features", 100000, "features.max_features must be in [10, 100000]"},
      {"odometry.features.fast_threshold", 255, "features.fast_threshold must be in [1, 255]"},
      {"odometry.features.ransac_iterations", 100000, "features.ransac_iterations must be in [1, 100000]"},
      {"odometry.features.guided_rounds", 20, "features.guided_rounds must be in [1, 20]"},
      {"odometry.photometric.alignment.iterations", 1000, "photometric.iterations must be in [1, 1000]"},
      {"odometry.photometric.alignment.max_points", 1000000, "photometric.max_points must be in [10, 1000000]"},
      {"odometry.direct.tracking.alignment.iterations", 1000, "photometric.iterations must be in [1, 1000]"},
      {"manhattan.vanishing_points.iterations", 100000, "'iterations' must be in [1, 100000]"},
      {"manhattan.vanishing_points.refine_iterations", 1000, "'refine_iterations' must be in [0, 1000]"},
      {"loop_closure.candidates", 100, "loop_closure options: candidates must be in [1, 100]"},
      {"optimisation.final_iterations", 1000, "optimisation options: final_iterations must be in [1, 1000]"},
      {"segment.classical.work_width", 4096, "segment.classical.work_width must be in [16, 4096]"},
      {"segment.learned.input_height", 4096, "segment.learned: input size must be at most 4096"},
      {"segment.learned.guided_radius", 256, "segment.learned.guided_radius must be in [1, 256]"},
      {"backend.window.window_poses", 1000, "backend.window.window_poses must be in [1, 1000]"},
      {"backend.window.context_poses", 1000, "backend.window.context_poses must be in [0, 1000]"},
      {"backend.window.max_iterations", 1000, "backend.window.max_iterations must be in [1, 1000]"},
      {"backend.batch.max_iterations", 1000, "backend.batch.max_iterations must be in [1, 1000]"},
  };
  auto options_with = [](const std::string& dotted, long long value) {
    std::string yaml, indent;
    std::size_t start = 0;
    for (std::size_t dot; (dot = dotted.find('.', start)) != std::string::npos; start = dot + 1)
      yaml += indent + dotted.substr(start, dot - start) + ":\n", indent += "  ";
    yaml += indent + dotted.substr(start) + ": " + std::to_string(value) + "\n";
    RunOptions opt;
    load_options(write_temp("bound.yaml", yaml), opt);
    return opt;
  };
  RunOptions{}.check();
  for (const Case& c : cases) {
    EXPECT_NO_THROW(options_with(c.key, c.max).check()) << c.key;
    for (long long bad : {static_cast<long long>(c.max) + 1, 2000000000LL}) {
      try {
        options_with(c.key, bad).check();
        ADD_FAILURE() << c.key << " accepted " << bad;
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << c.key << ": " << e.what();
      }
    }
  }
  // segment.onnx is checked only with backend onnx (it needs a model): its own check().
  OnnxSegmenterOptions onnx;
  onnx.input_width = onnx.input_height = 4096;
  EXPECT_NO_THROW(onnx.check());
  onnx.input_height = 4097;
  EXPECT_THROW(onnx.check(), Error);
}
