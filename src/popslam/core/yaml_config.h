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
// Fields may be bool, int, double, std::string, std::vector<double|int>, an
// enum with names (core/enum_names.h), or a nested options struct with its own
// visit() (read from a YAML sub-map). A key that moved is declared with
// v.renamed("old", "new.path"): reading the old key is an error naming the new.
#include <yaml-cpp/yaml.h>

#include <array>
#include <ostream>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "popslam/core/enum_names.h"
#include "popslam/core/error.h"

namespace popslam {

template <class T, class = void>
struct HasVisit : std::false_type {};
template <class T>
struct HasVisit<T, std::void_t<decltype(std::declval<T&>().visit(std::declval<int&>()))>>
    : std::true_type {};

/// Reads a YAML map into options; unknown keys, wrong types and non-finite
/// reals are InputErrors naming the file and line.
class YamlReader {
 public:
  /// prefix: the dotted path of this map ("odometry.features."), for messages.
  YamlReader(const YAML::Node& node, std::string file, std::string prefix = "")
      : node_(node), file_(std::move(file)), prefix_(std::move(prefix)) {
    check_unique_keys(node_, file_);
  }

  template <class T>
  void operator()(const char* key, T& field, const char* /*doc*/) {
    seen_.insert(key);
    const YAML::Node child = node_[key];
    if (!child) return;
    if constexpr (HasVisit<T>::value) {
      require(child.IsMap(), file_, line_of(child), std::string("'") + key + "' must be a map");
      YamlReader sub(child, file_, prefix_ + key + ".");
      field.visit(sub);
      sub.finish();
    } else if constexpr (std::is_enum_v<T>) {
      std::string name;
      try {
        name = child.as<std::string>();
      } catch (const YAML::Exception&) {
        throw InputError(file_, line_of(child), std::string("bad value for '") + key + "'");
      }
      bool found = false;
      for (const auto& n : enum_names(T{}))
        if (name == n.name) {
          field = n.value;
          found = true;
        }
      if (!found)
        throw InputError(file_, line_of(child),
                         std::string("bad value '") + name + "' for '" + key + "': one of " + enum_name_list<T>());
    } else {
      try {
        field = child.as<T>();
      } catch (const YAML::Exception&) {
        throw InputError(file_, line_of(child), std::string("bad value for '") + key + "'");
      }
      // Every real option is read here: no option means anything by .inf or .nan (none has
      // an infinite default), and a non-finite sigma or bound poisons everything downstream.
      if constexpr (std::is_same_v<T, double>) {
        require_finite(child, key);
      } else if constexpr (std::is_same_v<T, std::vector<double>>) {
        for (std::size_t i = 0; i < child.size(); ++i) require_finite(child[i], key);
      }
    }
  }

  /// A key that was renamed or moved: its presence is an error naming where it went.
  void renamed(const std::string& old_key, const std::string& new_key) const {
    if (const YAML::Node child = node_[old_key])
      throw InputError(file_, line_of(child), "'" + old_key + "' is now '" + new_key + "'");
  }
  /// A key that was a value and is now a map: a value there is an error naming the new key.
  void renamed_if_scalar(const std::string& key, const std::string& new_key) const {
    if (const YAML::Node child = node_[key]; child && child.IsScalar())
      throw InputError(file_, line_of(child), "'" + key + ": " + child.as<std::string>() + "' is now '" + new_key + "'");
  }

  /// Throws on keys that no field claimed (typos must not pass silently).
  void finish() const;

  /// A scalar that reads as a non-finite double is an InputError naming the dotted option.
  void require_finite(const YAML::Node& value, const std::string& key) const;

  static int line_of(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

  /// yaml-cpp keeps both entries of a repeated key and node[key] finds the
  /// first: a repeated key of a map is an InputError at its second line.
  static void check_unique_keys(const YAML::Node& map, const std::string& file);

 private:
  YAML::Node node_;
  std::string file_;
  std::string prefix_;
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
    } else if constexpr (std::is_enum_v<T>) {
      os_ << pad << key << ": " << enum_name(field) << "\n";
    } else {
      YAML::Emitter e;
      e << YAML::Flow << field;
      os_ << pad << key << ": " << e.c_str() << "\n";
    }
  }
  void renamed(const std::string&, const std::string&) const {}
  void renamed_if_scalar(const std::string&, const std::string&) const {}

 private:
  std::ostream& os_;
  int indent_;
};

/// Throws InputError(path, 0, "is a directory, not a file") for a directory
/// (reading one fails with a stream error that names no file).
void require_not_directory(const std::string& path);

/// An options check() knows the ranges but not the file: its Error names the
/// key. This rethrows it as an InputError at the line of the config file that
/// set that key (or, when the message names no key the file set, at the file
/// without a line: a default or a checked command-line value cannot break a
/// range, so the file did). InputErrors pass unchanged.
[[noreturn]] void rethrow_at_config_line(const std::string& path, const Error& e);

/// Runs check() (a lambda calling the options' check()) and places its range
/// errors in the YAML file at path (none when path is empty).
template <class Check>
void check_options_from(const std::string& path, Check&& check) {
  try {
    check();
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    if (path.empty()) throw;
    rethrow_at_config_line(path, e);
  }
}

/// Loads a YAML file (or nothing when path is empty) into opt.
template <class Opt>
void load_options(const std::string& path, Opt& opt) {
  if (path.empty()) return;
  require_not_directory(path);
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
