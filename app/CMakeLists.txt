add_executable(pdrig
  main.cpp
  commands.cpp)
target_link_libraries(pdrig PRIVATE pdrig::daq pdrig::config Boost::program_options)
