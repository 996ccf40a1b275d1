# The report's pieces, and the report of a real run opened in headless
# Chromium (run_browser_test.sh, browser_check.mjs).
popslam_add_test(test_report SOURCES test_report.cpp DEPS popslam_report)

add_test(NAME report_browser
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_browser_test.sh $<TARGET_FILE:popslam_cli>
          ${CMAKE_CURRENT_BINARY_DIR}/browser_run ${PROJECT_BINARY_DIR}/Testing/report_screenshot.png
          ${PROJECT_SOURCE_DIR}/web/node_modules)
set_tests_properties(report_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
