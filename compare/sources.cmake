# pdrig::compare: pairing of measured and simulated runs, metrics, SVG figures, reports.
add_library(pdrig_compare
  ${CMAKE_CURRENT_LIST_DIR}/session_comparison.cpp
  ${CMAKE_CURRENT_LIST_DIR}/compare_output.cpp
  ${CMAKE_CURRENT_LIST_DIR}/svg_plot.cpp
  ${CMAKE_CURRENT_LIST_DIR}/report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/report_figures.cpp
  ${CMAKE_CURRENT_LIST_DIR}/report_html.cpp
  ${CMAKE_CURRENT_LIST_DIR}/report_runs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/calibration_objective.cpp)
add_library(pdrig::compare ALIAS pdrig_compare)
target_link_libraries(pdrig_compare PUBLIC pdrig::daq PRIVATE HDF5::HDF5)
