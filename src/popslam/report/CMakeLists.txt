# The HTML report of a run (report_data.h, report_html.h): the run's files
# gathered into JSON and inlined with the viewer (web/src) and its libraries
# (web/node_modules, pinned by web/package-lock.json) into one HTML file.
# The viewer's files are embedded in the library at build time by the host
# tool embed_file; without web/node_modules (scripts/setup.sh runs npm ci)
# the library is built without them and `popslam report` says so.
set(POPSLAM_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(POPSLAM_WEB_MODULES ${POPSLAM_WEB_DIR}/node_modules)
set(POPSLAM_REPORT_ASSETS
  three.core.js=${POPSLAM_WEB_MODULES}/three/build/three.core.js
  three.module.js=${POPSLAM_WEB_MODULES}/three/build/three.module.js
  OrbitControls.js=${POPSLAM_WEB_MODULES}/three/examples/jsm/controls/OrbitControls.js
  uPlot.iife.min.js=${POPSLAM_WEB_MODULES}/uplot/dist/uPlot.iife.min.js
  uPlot.min.css=${POPSLAM_WEB_MODULES}/uplot/dist/uPlot.min.css
  report.html=${POPSLAM_WEB_DIR}/src/report.html
  report.css=${POPSLAM_WEB_DIR}/src/report.css
  loader.js=${POPSLAM_WEB_DIR}/src/loader.js
  main.js=${POPSLAM_WEB_DIR}/src/main.js
  viewer.js=${POPSLAM_WEB_DIR}/src/viewer.js
  plots.js=${POPSLAM_WEB_DIR}/src/plots.js
  strip.js=${POPSLAM_WEB_DIR}/src/strip.js)
set(asset_files "")
set(have_assets TRUE)
foreach(a IN LISTS POPSLAM_REPORT_ASSETS)
  string(REGEX REPLACE "^[^=]*=" "" f "${a}")
  list(APPEND asset_files ${f})
  if(NOT EXISTS ${f})
    set(have_assets FALSE)
  endif()
endforeach()

set(assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
if(have_assets)
  add_executable(popslam_embed_file embed_file.cpp)
  popslam_set_options(popslam_embed_file)
  add_custom_command(OUTPUT ${assets_cpp}
    COMMAND popslam_embed_file ${assets_cpp} ${POPSLAM_REPORT_ASSETS}
    DEPENDS popslam_embed_file ${asset_files}
    COMMENT "Embedding the report viewer (web/src, three.js, uPlot)")
else()
  message(WARNING "web/node_modules is missing (or lacks three / uplot): popslam is built without the report "
                  "viewer and `popslam report` will fail. Run scripts/setup.sh (it runs npm ci in web/), then "
                  "configure again.")
  file(WRITE ${assets_cpp}.in
    "// No report viewer: web/node_modules was missing at configure time.\n"
    "#include \"popslam/report/report_assets.h\"\n"
    "namespace popslam {\n"
    "bool report_viewer_built() { return false; }\n"
    "std::optional<std::string_view> report_asset(std::string_view) { return std::nullopt; }\n"
    "}  // namespace popslam\n")
  configure_file(${assets_cpp}.in ${assets_cpp} COPYONLY)
endif()

popslam_add_stage(report
  SOURCES report_data.cpp report_html.cpp ply_cloud.cpp keyframe_thumbnails.cpp edge_overlay.cpp base64.cpp ${assets_cpp}
  DEPS popslam_eval popslam_io popslam_geometry popslam_core
       opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json spdlog::spdlog)
