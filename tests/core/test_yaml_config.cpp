#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "popslam/core/yaml_config.h"

namespace popslam {
namespace {

struct Inner {
  double ratio = 0.5;
  template <class V>
  void visit(V& v) {
    v("ratio", ratio, "a ratio");
  }
};

struct Outer {
  int count = 3;
  bool flag = false;
  std::string name = "x";
  std::vector<double> values{1.0, 2.0};
  Inner inner;
  template <class V>
  void visit(V& v) {
    v("count", count, "a count");
    v("flag", flag, "a flag");
    v("name", name, "a name");
    v("values", values, "some values");
    v("inner", inner, "nested options");
  }
};

Outer read(const std::string& text) {
  Outer o;
  YamlReader r(YAML::Load(text), "cfg.yaml");
  o.visit(r);
  r.finish();
  return o;
}

}  // namespace

TEST(YamlConfig, ReadsGivenKeysAndKeepsDefaults) {
  const Outer o = read("count: 7\ninner:\n  ratio: 0.25\n");
  EXPECT_EQ(o.count, 7);
  EXPECT_FALSE(o.flag);
  EXPECT_EQ(o.name, "x");
  EXPECT_DOUBLE_EQ(o.inner.ratio, 0.25);
  ASSERT_EQ(o.values.size(), 2u);
}

TEST(YamlConfig, UnknownKeyNamesLine) {
  try {
    read("count: 7\ncuont: 8\n");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("cuont"), std::string::npos);
  }
}

// A list as a key ("[1, 2]: 3") is no option name: an InputError at its line, not yaml-cpp's
// bad conversion (the same bug fuzz_synth_files found in scene files).
TEST(YamlConfig, ListAsAKeyNamesLine) {
  try {
    read("count: 7\n[1, 2]: 3\n");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("a key must be a name"), std::string::npos) << e.what();
  }
}

TEST(YamlConfig, WrongTypeNamesLine) {
  try {
    read("flag: true\ncount: many\n");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
  }
}

// yaml-cpp keeps both entries and node[key] returns the first: a repeated key
// (at the top or in a nested map) is an error at the second one's line.
TEST(YamlConfig, DuplicateKeyNamesTheSecondLine) {
  try {
    read("count: 7\nflag: true\ncount: 8\n");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.file(), "cfg.yaml");
    EXPECT_NE(std::string(e.what()).find("duplicate key 'count' (first at line 1)"), std::string::npos) << e.what();
  }
  try {
    read("inner:\n  ratio: 0.1\n  ratio: 0.2\n");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("'ratio'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read("count: 7\ninner:\n  ratio: 0.1\n").count, 7);  // same key name at two levels is fine
}

TEST(YamlConfig, DirectoryIsNotAConfigFile) {
  const std::string dir = ::testing::TempDir();
  Outer o;
  try {
    load_options(dir, o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": is a directory, not a file");
  }
}

TEST(YamlConfig, WriterOutputReadsBackToDefaults) {
  Outer o;
  o.count = 11;
  o.inner.ratio = 0.125;
  std::ostringstream os;
  YamlWriter w(os);
  o.visit(w);
  const Outer back = read(os.str());
  EXPECT_EQ(back.count, 11);
  EXPECT_DOUBLE_EQ(back.inner.ratio, 0.125);
  EXPECT_EQ(back.values, o.values);
}

}  // namespace popslam

namespace popslam {

// Every double (and element of a vector of doubles) must be finite: the message names the
// file, the value's line and the dotted option.
TEST(YamlConfig, NonFiniteRealsNameTheDottedOption) {
  struct Case {
    const char* text;
    int line;
    const char* what;
  };
  const Case cases[] = {
      {"count: 7\ninner:\n  ratio: .inf\n", 3, "option 'inner.ratio' must be a finite number (got '.inf')"},
      {"inner:\n  ratio: -.inf\n", 2, "option 'inner.ratio' must be a finite number (got '-.inf')"},
      {"inner: {ratio: .NaN}\n", 1, "option 'inner.ratio' must be a finite number (got '.NaN')"},
      {"flag: true\nvalues: [1, .nan, 3]\n", 2, "option 'values' must be a finite number (got '.nan')"},
      {"values:\n  - 1\n  - .Inf\n", 3, "option 'values' must be a finite number (got '.Inf')"},
  };
  for (const Case& c : cases) {
    try {
      read(c.text);
      ADD_FAILURE() << "accepted " << c.text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), c.line) << c.text;
      EXPECT_EQ(std::string(e.what()), std::string("cfg.yaml:") + std::to_string(c.line) + ": " + c.what);
    }
  }
  // Out of double's range is not a number yaml-cpp reads: refused as a bad value.
  EXPECT_THROW(read("inner:\n  ratio: 1e400\n"), InputError);
  // The largest finite doubles are still read (range checks are each option's own).
  EXPECT_EQ(read("inner:\n  ratio: 1.7e308\n").inner.ratio, 1.7e308);
  EXPECT_EQ(read("values: [-1e308, 0]\n").values.front(), -1e308);
}

}  // namespace popslam

namespace popslam {
namespace {

// A file for check_options_from (it re-reads the file to find the line).
std::string write_config(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / ("popslam_test_" + name + ".yaml");
  std::ofstream(p) << text;
  return p.string();
}

std::string range_error(const std::string& path, const std::string& message) {
  try {
    check_options_from(path, [&] { throw Error(message); });
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

}  // namespace

TEST(YamlConfig, RangeErrorsFromCheckNameTheLineThatSetTheKey) {
  const std::string path = write_config("range", "count: 7\ninner:\n  ratio: 2.5\n  other_ratio: 1\n");
  // The leaf name in the message finds the one key the file set.
  EXPECT_EQ(range_error(path, "inner options: ratio must be in (0, 1]"),
            path + ":3: inner options: ratio must be in (0, 1]");
  EXPECT_EQ(range_error(path, "count must be <= 5"), path + ":1: count must be <= 5");
  // A dotted name in the message wins over leaf names.
  EXPECT_EQ(range_error(path, "inner.other_ratio must be < 1."), path + ":4: inner.other_ratio must be < 1.");
  // A message that names no key of the file still names the file.
  EXPECT_EQ(range_error(path, "every sigma must be > 0"), path + ": every sigma must be > 0");
}

TEST(YamlConfig, RangeErrorsPickTheKeyOfTheSectionTheMessageNames) {
  const std::string path = write_config("section", "a:\n  ratio: 0.5\nb:\n  ratio: 7\n");
  EXPECT_EQ(range_error(path, "b options: ratio must be in (0, 1]"), path + ":4: b options: ratio must be in (0, 1]");
  // Two keys and no section to tell them apart: both lines, no guess.
  EXPECT_EQ(range_error(path, "ratio must be in (0, 1]"), path + ": ratio must be in (0, 1] (set at lines 2, 4)");
}

TEST(YamlConfig, RangeErrorsWithoutAConfigFileAndInputErrorsPassUnchanged) {
  EXPECT_THROW(check_options_from("", [] { throw Error("ratio must be > 0"); }), Error);
  try {
    check_options_from("", [] { throw Error("ratio must be > 0"); });
  } catch (const InputError&) {
    FAIL() << "no file: the message stays an Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "ratio must be > 0");
  }
  const std::string path = write_config("input", "ratio: 3\n");
  EXPECT_EQ(range_error(path, "x"), path + ": x");
  try {
    check_options_from(path, [] { throw InputError("other.yaml", 9, "bad"); });
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "other.yaml");
    EXPECT_EQ(e.line(), 9);
  }
}

}  // namespace popslam

namespace popslam {

TEST(YamlConfig, RangeErrorsNeverBlameAKeyOfAnotherSection) {
  // "every" is a key of a and a word of the message; the message is about section b, where the
  // file set no key it names (b.sigma would be line 4: RangeErrorsPickTheKeyOfTheSection...).
  const std::string path = write_config("other", "a:\n  every: 3\nb:\n  gain: -1\n");
  std::string what;
  try {
    check_options_from(path, [] { throw Error("b options: every sigma must be > 0"); });
  } catch (const InputError& e) {
    what = e.what();
  }
  EXPECT_EQ(what, path + ": b options: every sigma must be > 0");
}

}  // namespace popslam
