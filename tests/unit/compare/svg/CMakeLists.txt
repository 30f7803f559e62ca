pdrig_test(test_compare_svg LABEL unit
  SOURCES test_svg_plot.cpp
  LIBS pdrig::compare)
