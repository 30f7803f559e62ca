# pdrig report in headless Chromium (needs the chromium and libxml2-utils packages).
pdrig_test(test_report_browser LABEL verification
  SOURCES test_report_browser.cpp
  LIBS pdrig::daq nlohmann_json::nlohmann_json)
add_dependencies(test_report_browser pdrig)
