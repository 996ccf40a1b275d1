#include "popslam/core/yaml_config.h"

#include <cmath>
#include <filesystem>
#include <map>

namespace popslam {

void YamlReader::check_unique_keys(const YAML::Node& map, const std::string& file) {
  if (!map.IsDefined() || !map.IsMap()) return;
  std::map<std::string, int> first_line;
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    const std::string key = it->first.Scalar();
    const int line = line_of(it->first);
    const auto [prev, fresh] = first_line.emplace(key, line);
    if (!fresh)
      throw InputError(file, line, "duplicate key '" + key + "' (first at line " + std::to_string(prev->second) + ")");
  }
}

void YamlReader::require_finite(const YAML::Node& value, const std::string& key) const {
  if (!std::isfinite(value.as<double>()))
    throw InputError(file_, line_of(value),
                     "option '" + prefix_ + key + "' must be a finite number (got '" + value.Scalar() + "')");
}

void require_not_directory(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, 0, "is a directory, not a file");
}

void YamlReader::finish() const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    if (!seen_.count(key)) throw InputError(file_, line_of(it->first), "unknown key '" + key + "'");
  }
}

}  // namespace popslam
