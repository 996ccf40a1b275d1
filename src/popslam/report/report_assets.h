#pragma once
// The report viewer's files (web/src and the libraries web/package-lock.json
// pins), embedded in the binary at build time by embed_file. A build without
// web/node_modules has none (CMake warns; report_viewer_built() is false).
#include <optional>
#include <string_view>

namespace popslam {

bool report_viewer_built();
/// The bytes of an embedded file by name ("three", "report.html", ...).
std::optional<std::string_view> report_asset(std::string_view name);

}  // namespace popslam
