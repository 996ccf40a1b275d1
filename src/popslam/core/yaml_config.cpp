#include "popslam/core/yaml_config.h"

namespace popslam {

void YamlReader::finish() const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    if (!seen_.count(key)) throw InputError(file_, line_of(it->first), "unknown key '" + key + "'");
  }
}

}  // namespace popslam
