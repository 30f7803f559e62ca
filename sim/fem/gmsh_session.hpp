#pragma once
// Scoped use of the Gmsh library (global state, not thread-safe): one session at a time,
// quiet, finalised on exit. Internal to sim/fem. Gmsh sets the process's OpenMP thread count
// to its General.NumThreads (1) when it starts: the session restores the caller's count on
// exit, or every later OpenMP region of the process (the DEM's force loop) ran on one
// thread after an FE body was meshed.
#include <mutex>
#include <string>
#include <vector>

#include <gmsh.h>
#include <omp.h>

#include "sim/fem/mesh.hpp"

namespace pdrig::sim::fem::detail {

class GmshSession {
 public:
  GmshSession() : lock_(mutex()), threads_(omp_get_max_threads()) {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 1);
  }
  ~GmshSession() {
    gmsh::finalize();
    omp_set_num_threads(threads_);
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

  /// Throws MeshError(context + Gmsh's last error) if Gmsh logged an error.
  static void check(const std::string& context) {
    std::string err;
    gmsh::logger::getLastError(err);
    if (!err.empty()) throw MeshError(context + ": " + err);
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  int threads_;  // the caller's OpenMP thread count
};

/// Physical group of the entities `tags` of dimension dim, named (Gmsh 4.8 API).
void add_named_group(int dim, const std::vector<int>& tags, const std::string& name);

/// The mesh of the current Gmsh model: 3-D elements (Tet4/Tet10, other types rejected) and
/// physical groups as node sets (all dimensions) and element sets (volumes).
Mesh mesh_from_gmsh_model(const std::string& source);

}  // namespace pdrig::sim::fem::detail
