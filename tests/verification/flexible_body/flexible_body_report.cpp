// Prints the clamped-at-the-bore elastic frequencies of a gear body and the wall time of
// building its modal model (mesh, assembly, modes, load mapping).
// Usage: flexible_body_report GEAR.json [MODES] [E_PA NU RHO]   (default 12 modes, steel)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "sim/coupling/flexible_body.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::puts("usage: flexible_body_report GEAR.json [MODES] [E_PA NU RHO]");
    return argc < 2 ? 2 : 0;
  }
  try {
    using namespace pdrig::sim;
    coupling::FlexibleBodySpec s;
    s.gear = fem::load_gear_body(argv[1]);
    s.modes = argc > 2 ? std::atoi(argv[2]) : 12;
    s.material = {argc > 5 ? std::atof(argv[3]) : 2.1e11, argc > 5 ? std::atof(argv[4]) : 0.3,
                  argc > 5 ? std::atof(argv[5]) : 7850.0};
    s.damping_ratio = 0.02;
    s.sensor_point_m = {0, s.gear.pitch_radius_m(), s.gear.face_width_m / 2};
    const auto t0 = std::chrono::steady_clock::now();
    auto m = coupling::build_flexible_body_model(s, [](const std::string& st) { std::fprintf(stderr, "%s\n", st.c_str()); });
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("nodes %zu, elements %zu, free DOFs %zu, body mass %.3f kg\n", m->mesh.node_count(),
                m->mesh.element_count(), m->dofs.free_count(), m->body_mass_kg);
    std::printf("build: mesh %.2f s, assembly %.2f s, modes %.2f s, total %.2f s\n", m->mesh_seconds,
                m->assembly_seconds, m->modal_seconds, total);
    std::printf("mode  f [Hz]   L_x [sqrt kg]  L_y  L_rz [sqrt kg m]  (L_rz free-DOF only)\n");
    for (int r = 0; r < s.modes; ++r)
      std::printf("%3d  %9.1f  %9.4f %9.4f %9.5f  (%9.5f)\n", r + 1, m->omega_rad_per_s[r] / (2 * M_PI),
                  m->hub_participation(r, 0), m->hub_participation(r, 1), m->hub_participation(r, 2),
                  m->free_participation(r, 2));
    std::printf("cavity: %zu triangles, z %.4f..%.4f m; rim radius %.4f m, %zu bands\n", m->cavity.wall.triangles.size(),
                m->cavity_z_lo_m, m->cavity_z_hi_m, m->rim_radius_m, m->rim_bands.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
