# pdrig::sim_dem: discrete-element engine for the particle damper (docs/model.md sections 3-4).
find_package(OpenMP REQUIRED COMPONENTS CXX)
# The explicit-SIMD contact kernels (AVX2, AVX-512F) are x86-64 code: built where the target
# processor is x86-64, elsewhere the reference loop alone (PDRIG_DEM_SIMD OFF: the library
# then offers no other target; docs/dem-config.md, "Contact kernel and CPU").
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(pdrig_dem_x86_64 ON)
else()
  set(pdrig_dem_x86_64 OFF)
endif()
option(PDRIG_DEM_SIMD "build the DEM's x86-64 AVX2 / AVX-512F contact kernels (xsimd)" ${pdrig_dem_x86_64})
if(PDRIG_DEM_SIMD AND NOT pdrig_dem_x86_64)
  message(FATAL_ERROR "PDRIG_DEM_SIMD=ON needs an x86-64 target; CMAKE_SYSTEM_PROCESSOR is ${CMAKE_SYSTEM_PROCESSOR}")
endif()
if(PDRIG_DEM_SIMD)
  # Debian libxsimd-dev (header-only): explicit SIMD of the contact kernel. Its headers only:
  # Debian's imported target also links xtl (xsimd's optional xtensor support), not installed.
  find_package(xsimd 8 REQUIRED)
  message(STATUS "DEM contact kernels: reference, avx2, avx512 (chosen at run time)")
else()
  message(STATUS "DEM contact kernels: reference only (${CMAKE_SYSTEM_PROCESSOR}, PDRIG_DEM_SIMD OFF)")
endif()
add_library(pdrig_sim_dem
  material.cpp
  wall_mesh.cpp
  sphere_triangle.cpp
  block_partition.cpp
  cell_grid.cpp
  triangle_grid.cpp
  pair_list.cpp
  wall_load_book.cpp
  engine.cpp
  neighbour_search.cpp
  wall_contacts.cpp
  integrator.cpp
  scenario.cpp
  vtk_writer.cpp
  contact/contact_law.cpp
  contact/hertz_mindlin.cpp
  contact/linear_spring_dashpot.cpp
  contact/registry.cpp)
add_library(pdrig::sim_dem ALIAS pdrig_sim_dem)
target_include_directories(pdrig_sim_dem PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(pdrig_sim_dem PUBLIC pdrig::config Eigen3::Eigen OpenMP::OpenMP_CXX)
# The force loop is the hot path of every damper run. No FMA contraction, so the reference
# contact kernel and its AVX2 and AVX-512 builds give the same bits; no errno from sqrt, so
# the kernel vectorises.
target_compile_options(pdrig_sim_dem PRIVATE -O3 -ffp-contract=off -fno-math-errno)
# The batched contact kernel computes both sides of every branch and selects; without
# trap semantics the compiler may then if-convert (values are the same IEEE results).
set_source_files_properties(contact/hertz_mindlin.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
# The explicit-SIMD contact kernels, each file for its instruction set only; the library
# calls them where the CPU has it (contact/hertz_mindlin.cpp, PDRIG_DEM_SIMD_X86_64).
if(PDRIG_DEM_SIMD)
  target_sources(pdrig_sim_dem PRIVATE contact/hertz_mindlin_avx2.cpp contact/hertz_mindlin_avx512.cpp)
  set_source_files_properties(contact/hertz_mindlin.cpp PROPERTIES COMPILE_DEFINITIONS PDRIG_DEM_SIMD_X86_64=1)
  set_source_files_properties(contact/hertz_mindlin_avx2.cpp PROPERTIES COMPILE_OPTIONS -mavx2)
  # (GCC 12 warns that _mm512_undefined_pd(), the unused pass-through of its masked sqrt, is
  # uninitialised: GCC bug 105593, a false positive.)
  set_source_files_properties(contact/hertz_mindlin_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-Wno-maybe-uninitialized")
  target_include_directories(pdrig_sim_dem PRIVATE $<TARGET_PROPERTY:xsimd,INTERFACE_INCLUDE_DIRECTORIES>)
endif()
