#include "popslam/report/report_html.h"

#include <filesystem>
#include <fstream>

#include "popslam/core/error.h"
#include "popslam/report/report_assets.h"

namespace popslam {
namespace {

std::string_view asset(std::string_view name) {
  const auto a = report_asset(name);
  if (!a) throw Error("the report viewer lacks its file " + std::string(name) + " (rebuild popslam)");
  return *a;
}

void replace_all(std::string& s, std::string_view from, std::string_view to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
}

// Script text inside <script>: the HTML parser ends the element at any
// "</script" and changes state at "<!--". Escaped as "<\/script", "<\!--",
// which JavaScript reads as the same strings, regular expressions and comments.
std::string script_text(std::string_view js) {
  std::string s(js);
  replace_all(s, "</script", "<\\/script");
  replace_all(s, "</SCRIPT", "<\\/SCRIPT");
  replace_all(s, "<!--", "<\\!--");
  return s;
}

// The viewer's ES modules in dependency order (web/src/loader.js links them).
constexpr const char* kModules[][2] = {{"three-core", "three.core.js"},   {"three", "three.module.js"},
                                       {"orbit-controls", "OrbitControls.js"}, {"viewer", "viewer.js"},
                                       {"plots", "plots.js"},             {"strip", "strip.js"},
                                       {"main", "main.js"}};

void require_viewer() {
  if (!report_viewer_built())
    throw Error("this popslam was built without the report viewer (run scripts/setup.sh, which runs npm ci in web/)");
}

}  // namespace

std::string report_html(const nlohmann::json& data) {
  require_viewer();
  std::string json = data.dump();
  // '<' only occurs inside JSON strings, where \u003c reads the same: no
  // "</script>" in the data can end its element.
  replace_all(json, "<", "\\u003c");
  std::string modules;
  for (const auto& [name, file] : kModules)
    modules += std::string("<script type=\"text/plain\" data-module=\"") + name + "\">" + script_text(asset(file)) + "</script>\n";
  const std::pair<std::string_view, std::string> parts[] = {
      {"@uplot_css@", std::string(asset("uPlot.min.css"))},
      {"@report_css@", std::string(asset("report.css"))},
      {"@data@", json},
      {"@modules@", modules},
      {"@uplot_js@", script_text(asset("uPlot.iife.min.js"))},
      {"@loader_js@", script_text(asset("loader.js"))}};
  // Each marker of the template replaced once, in template order: text put
  // in is never searched again.
  const std::string_view tpl = asset("report.html");
  std::string html;
  std::size_t from = 0;
  for (const auto& [marker, text] : parts) {
    const std::size_t at = tpl.find(marker, from);
    if (at == std::string_view::npos) throw Error("report.html has no " + std::string(marker) + " after the previous marker");
    html.append(tpl.substr(from, at - from));
    html += text;
    from = at + marker.size();
  }
  html.append(tpl.substr(from));
  return html;
}

std::string write_report(const ReportOptions& opt, const std::string& out) {
  namespace fs = std::filesystem;
  require_viewer();  // before reading a large run for nothing
  const fs::path path = out.empty() ? fs::path(opt.run_dir) / "report.html" : fs::path(out);
  const std::string html = report_html(report_data(opt));
  // Appended, not "." + name: GCC 12 warns falsely (-Wrestrict) on the latter.
  std::string tmp_name(".");
  tmp_name += path.filename().string();
  tmp_name += ".partial";
  const fs::path tmp = path.parent_path() / tmp_name;
  {
    std::ofstream os(tmp, std::ios::binary);
    if (!os) throw InputError(path.string(), 0, "cannot write file");
    os << html;
    os.close();
    if (!os) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(path.string(), 0, "cannot write file (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path.string(), 0, "cannot replace file: " + ec.message());
  }
  return path.string();
}

}  // namespace popslam
