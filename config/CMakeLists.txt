configure_file(version.hpp.in ${PROJECT_BINARY_DIR}/generated/config/version.hpp @ONLY)

add_library(pdrig_config
  params.cpp
  units.cpp
  analysis_config.cpp
  session_manifest.cpp
  overrides.cpp)
add_library(pdrig::config ALIAS pdrig_config)
target_include_directories(pdrig_config PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_link_libraries(pdrig_config PUBLIC nlohmann_json::nlohmann_json)
