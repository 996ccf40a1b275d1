#pragma once
// The report as one self-contained HTML file: web/src/report.html with the
// embedded styles, libraries (three.js, OrbitControls, uPlot) and viewer
// modules inlined, and the run's data as JSON (report/report_data.h).
// Nothing is fetched when it is opened. Same data, same bytes.
#include <nlohmann/json.hpp>
#include <string>

#include "popslam/report/report_data.h"

namespace popslam {

/// Throws popslam::Error when this popslam was built without the viewer.
std::string report_html(const nlohmann::json& data);

/// report_data + report_html written to out (empty: run_dir/report.html)
/// through a temporary file in the same folder, renamed over out: a reader
/// never sees half a report. Returns the path written.
std::string write_report(const ReportOptions& opt, const std::string& out = "");

}  // namespace popslam
