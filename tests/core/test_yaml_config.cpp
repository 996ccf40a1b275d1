#include <gtest/gtest.h>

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
