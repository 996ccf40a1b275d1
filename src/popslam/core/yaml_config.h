#pragma once
// One description per option field: every options struct has
//
//   template <class V> void visit(V& v) {
//     v("name", field, "what it means [unit]");
//     ...
//   }
//
// and the same visit() drives reading YAML, writing the documented defaults
// and any CLI binding, so parse, print and defaults cannot drift apart.
// Fields may be bool, int, double, std::string, std::vector<double|int>, or a
// nested options struct with its own visit() (read from a YAML sub-map).
#include <yaml-cpp/yaml.h>

#include <ostream>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "popslam/core/error.h"

namespace popslam {

template <class T, class = void>
struct HasVisit : std::false_type {};
template <class T>
struct HasVisit<T, std::void_t<decltype(std::declval<T&>().visit(std::declval<int&>()))>>
    : std::true_type {};

/// Reads a YAML map into options; unknown keys and wrong types are InputErrors
/// naming the file and line.
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string file) : node_(node), file_(std::move(file)) {}

  template <class T>
  void operator()(const char* key, T& field, const char* /*doc*/) {
    seen_.insert(key);
    const YAML::Node child = node_[key];
    if (!child) return;
    if constexpr (HasVisit<T>::value) {
      require(child.IsMap(), file_, line_of(child), std::string("'") + key + "' must be a map");
      YamlReader sub(child, file_);
      field.visit(sub);
      sub.finish();
    } else {
      try {
        field = child.as<T>();
      } catch (const YAML::Exception&) {
        throw InputError(file_, line_of(child), std::string("bad value for '") + key + "'");
      }
    }
  }

  /// Throws on keys that no field claimed (typos must not pass silently).
  void finish() const;

  static int line_of(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

 private:
  YAML::Node node_;
  std::string file_;
  std::set<std::string> seen_;
};

/// Writes options as commented YAML (the documented defaults).
class YamlWriter {
 public:
  explicit YamlWriter(std::ostream& os, int indent = 0) : os_(os), indent_(indent) {}

  template <class T>
  void operator()(const char* key, T& field, const char* doc) {
    const std::string pad(indent_, ' ');
    os_ << pad << "# " << doc << "\n";
    if constexpr (HasVisit<T>::value) {
      os_ << pad << key << ":\n";
      YamlWriter sub(os_, indent_ + 2);
      field.visit(sub);
    } else {
      YAML::Emitter e;
      e << YAML::Flow << field;
      os_ << pad << key << ": " << e.c_str() << "\n";
    }
  }

 private:
  std::ostream& os_;
  int indent_;
};

/// Loads a YAML file (or nothing when path is empty) into opt.
template <class Opt>
void load_options(const std::string& path, Opt& opt) {
  if (path.empty()) return;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, 0, "cannot open config file");
  } catch (const YAML::ParserException& e) {
    throw InputError(path, e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
  if (root.IsNull()) return;
  require(root.IsMap(), path, 1, "config must be a YAML map");
  YamlReader r(root, path);
  opt.visit(r);
  r.finish();
}

}  // namespace popslam
