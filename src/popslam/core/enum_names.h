#pragma once
// Names of enum options, read and written by YAML (core/yaml_config.h) and
// by the command line.
#include <array>
#include <string>

#include "popslam/core/error.h"

namespace popslam {

/// One name of an enum option. An enum E read from YAML provides, found by
/// argument-dependent lookup, `constexpr std::array<EnumName<E>, N> enum_names(E)`.
template <class E>
struct EnumName {
  const char* name;
  E value;
};

/// The name of e (nullptr when it has none).
template <class E>
const char* enum_name(E e) {
  for (const auto& n : enum_names(E{}))
    if (n.value == e) return n.name;
  return nullptr;
}

/// The valid names of E, comma separated (for error messages).
template <class E>
std::string enum_name_list() {
  std::string out;
  for (const auto& n : enum_names(E{})) out += (out.empty() ? "" : ", ") + std::string(n.name);
  return out;
}

/// The value named name; throws popslam::Error listing the valid names.
template <class E>
E parse_enum(const std::string& name, const char* what) {
  for (const auto& n : enum_names(E{}))
    if (name == n.name) return n.value;
  throw Error(std::string(what) + ": '" + name + "' is not one of " + enum_name_list<E>());
}

}  // namespace popslam
