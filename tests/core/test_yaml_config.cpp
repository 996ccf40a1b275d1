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
