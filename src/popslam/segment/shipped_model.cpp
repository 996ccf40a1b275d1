#include "popslam/segment/shipped_model.h"

#include <cstdlib>
#include <filesystem>

#include "popslam/core/error.h"

namespace popslam {

namespace fs = std::filesystem;

std::vector<std::string> model_search_dirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("POPSLAM_MODEL_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && !exe.empty()) dirs.push_back((exe.parent_path() / ".." / "share" / "popslam" / "models").lexically_normal().string());
  dirs.emplace_back(POPSLAM_SOURCE_MODELS_DIR);
  return dirs;
}

std::string find_shipped_model(const std::string& file) {
  const std::vector<std::string> dirs = model_search_dirs();
  std::string looked;
  for (const auto& d : dirs) {
    const fs::path p = fs::path(d) / file;
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.string();
    looked += (looked.empty() ? "" : ", ") + d;
  }
  throw InputError(file, 0, "shipped model not found; looked in " + looked + " (set POPSLAM_MODEL_DIR or segment.learned.model)");
}

}  // namespace popslam
