# pdrig::compare: pairing of measured and simulated runs, metrics, SVG figures, reports.
add_library(pdrig_compare
  session_comparison.cpp
  compare_output.cpp
  svg_plot.cpp
  report.cpp
  report_figures.cpp
  report_html.cpp
  report_sections.cpp
  report_runs.cpp
  calibration_objective.cpp
  calibration_noise_floor.cpp
  sensor_response.cpp)
add_library(pdrig::compare ALIAS pdrig_compare)
target_link_libraries(pdrig_compare PUBLIC pdrig::daq)
