cmake_minimum_required(VERSION 3.25)
project(pdrig VERSION 0.1.0 DESCRIPTION "Particle-damper gearbox test rig: acquisition, analysis, simulation"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PDRIG_BUILD_TESTS "Build the unit and verification tests" ${PROJECT_IS_TOP_LEVEL})
option(PDRIG_BUILD_BENCH "Build the benchmark programs under bench/" ${PROJECT_IS_TOP_LEVEL})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3 fftw3f)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)

# -Wshadow: a local that hides another name is a bug waiting to happen (issue 16); every project target.
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)

add_subdirectory(config)
add_subdirectory(daq)
add_subdirectory(sim)
add_subdirectory(compare)
add_subdirectory(app)

if(PDRIG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PDRIG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
