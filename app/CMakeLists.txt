add_executable(pdrig
  main.cpp
  commands.cpp
  cli.cpp
  cmd_analyze.cpp
  cmd_convert.cpp
  cmd_emulate.cpp)
target_link_libraries(pdrig PRIVATE pdrig::daq pdrig::config Boost::program_options)
