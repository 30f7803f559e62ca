# Simulation cases and their points: what pdrig sim and pdrig sweep run.
add_library(pdrig_sim_case sim_case.cpp anti_alias.cpp)
add_library(pdrig::sim_case ALIAS pdrig_sim_case)
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(pdrig_sim_case PUBLIC pdrig::config pdrig::sim_gear pdrig::sim_coupling
                      nlohmann_json::nlohmann_json PRIVATE OpenMP::OpenMP_CXX)
