#include "popslam/core/yaml_config.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <utility>
#include <vector>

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

namespace {

// Every key below a map with its dotted name and line ("odometry.direct.max_iterations").
void collect_keys(const YAML::Node& map, const std::string& prefix, std::vector<std::pair<std::string, int>>& out) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    const std::string name = prefix + it->first.Scalar();
    if (it->second.IsMap())
      collect_keys(it->second, name + ".", out);
    else
      out.emplace_back(name, YamlReader::line_of(it->first));
  }
}

// The words of a message that can be option names ("min_inliers", "odometry.direct").
std::set<std::string> identifier_tokens(const std::string& text) {
  std::set<std::string> tokens;
  std::string cur;
  for (const char c : text + " ") {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.') {
      cur += c;
    } else if (!cur.empty()) {
      while (!cur.empty() && cur.back() == '.') cur.pop_back();  // a full stop, not a path
      if (!cur.empty()) tokens.insert(cur);
      cur.clear();
    }
  }
  return tokens;
}

std::string leaf_of(const std::string& dotted) {
  const auto dot = dotted.rfind('.');
  return dot == std::string::npos ? dotted : dotted.substr(dot + 1);
}

}  // namespace

void rethrow_at_config_line(const std::string& path, const Error& e) {
  const std::string message = e.what();
  std::vector<std::pair<std::string, int>> keys;
  try {
    collect_keys(YAML::LoadFile(path), "", keys);
  } catch (const YAML::Exception&) {
    throw InputError(path, 0, message);  // it was read a moment ago; name the file at least
  }
  const std::set<std::string> tokens = identifier_tokens(message);
  std::set<std::string> leaves;  // "photometric.iterations" names a key ending in "iterations"
  for (const auto& t : tokens) leaves.insert(leaf_of(t));
  // Keys the message names by a dotted tail ("direct.max_iterations") win; else by their last part.
  const auto ends_with = [](const std::string& key, const std::string& tail) {
    return key == tail || (key.size() > tail.size() && key.compare(key.size() - tail.size(), tail.size(), tail) == 0 &&
                           key[key.size() - tail.size() - 1] == '.');
  };
  std::vector<std::pair<std::string, int>> hits;
  for (const auto& k : keys)
    if (std::any_of(tokens.begin(), tokens.end(),
                    [&](const std::string& t) { return t.find('.') != std::string::npos && ends_with(k.first, t); }))
      hits.push_back(k);
  if (hits.empty())
    for (const auto& k : keys)
      if (leaves.count(leaf_of(k.first))) hits.push_back(k);
  // "loop_closure options: ratio must be ...": a short head before the first ':' names the
  // section; a key the message names outside it is another option of the same name.
  const std::string head = message.substr(0, message.find(':'));
  const bool has_section = head.size() < message.size() && std::count(head.begin(), head.end(), ' ') <= 2 &&
                           std::all_of(head.begin(), head.end(), [](char c) {
                             return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == ' ';
                           });
  if (has_section) {
    const std::set<std::string> section = identifier_tokens(head);
    std::vector<std::pair<std::string, int>> in_section;
    for (const auto& h : hits) {
      // "odometry.direct.x" is in "odometry.direct" and in each of its parts.
      const auto named = [&](const std::string& s) {
        if (h.first.rfind(s + ".", 0) == 0) return true;
        return s.find('.') == std::string::npos &&
               (h.first.find("." + s + ".") != std::string::npos || leaf_of(h.first) == s);
      };
      if (std::any_of(section.begin(), section.end(), named)) in_section.push_back(h);
    }
    // A head that is a description ("edge selection: ...") names no key: an identifier
    // like "vertical_vp_deg" is still the key, an English word like "every" may not be.
    if (in_section.empty())
      for (const auto& h : hits) {
        const std::string leaf = leaf_of(h.first);
        if (leaf.find('_') != std::string::npos || message.find(leaf + " must") != std::string::npos)
          in_section.push_back(h);
      }
    hits = in_section;
  }
  if (hits.size() == 1) throw InputError(path, hits.front().second, message);
  if (hits.empty()) throw InputError(path, 0, message);
  std::string lines;
  for (const auto& h : hits) lines += (lines.empty() ? "" : ", ") + std::to_string(h.second);
  throw InputError(path, 0, message + " (set at lines " + lines + ")");
}

void YamlReader::finish() const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (!it->first.IsScalar()) throw InputError(file_, line_of(it->first), "a key must be a name (not a list or map)");
    const std::string key = it->first.as<std::string>();
    if (!seen_.count(key)) throw InputError(file_, line_of(it->first), "unknown key '" + key + "'");
  }
}

}  // namespace popslam
