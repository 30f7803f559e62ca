// pdrig fem: the finite-element gear body (sim/fem). `pdrig fem modal` reads a mesh, holds a
// node set or puts bearing springs at it, and prints the lowest natural frequencies;
// `pdrig fem mesh` meshes the parametric gear body; `pdrig fem surface` writes a cavity wall
// as STL plus the element-ID map for the DEM.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "sim/fem/assembly.hpp"
#include "sim/fem/gear_body.hpp"
#include "sim/fem/mesh_io.hpp"
#include "sim/fem/wall_surface.hpp"
#include "sim/fem/modal.hpp"
#include "sim/fem/vtk_writer.hpp"

namespace pdrig::app {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

sim::fem::Material parse_material(const std::string& text) {
  const auto v = number_list(text, "--material");
  if (v.size() != 3) throw config::ConfigError("--material " + text + ": expected E_Pa,nu,rho_kg_per_m3 (e.g. 2.06e11,0.3,7850)");
  sim::fem::Material m{v[0], v[1], v[2]};
  try {
    m.check();
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError("--material " + text + ": " + e.what());
  }
  return m;
}

const char* const fem_modal_usage =
    "usage: pdrig fem modal --mesh FILE (.msh|.inp) --fix SET --material E,nu,rho [options]\n\n"
    "Lowest natural frequencies of a tetrahedral (C3D4/C3D10) mesh: linear elasticity,\n"
    "consistent mass, shift-invert Lanczos. --fix SET clamps a node set (all three\n"
    "displacements); --bearing SET --bearing-stiffness KR,KA puts radial/axial bearing\n"
    "springs [N/m, totals] on a node set instead (axis: z through the origin).\n"
    "Material in SI: Young's modulus [Pa], Poisson ratio, density [kg/m^3].";

/// nullopt after --help.
std::optional<po::variables_map> parse_fem_modal_options(int argc, char** argv) {
  po::options_description opts;
  opts.add_options()
    ("mesh", po::value<std::string>(), "mesh file (.msh Gmsh v4, .inp Abaqus/CalculiX)")
    ("modes", po::value<int>()->default_value(20), "number of modes")
    ("fix", po::value<std::string>(), "node set to clamp (comma-separated list for several)")
    ("bearing", po::value<std::string>(), "node set carrying bearing springs")
    ("bearing-stiffness", po::value<std::string>(), "KR,KA total radial and axial stiffness [N/m]")
    ("material", po::value<std::string>(), "E_Pa,nu,rho_kg_per_m3")
    ("solver", po::value<std::string>()->default_value("cholmod"), "cholmod | eigen_ldlt")
    ("tolerance", po::value<double>()->default_value(1e-10), "Lanczos relative tolerance on the Ritz values")
    ("subspace", po::value<int>()->default_value(0), "Lanczos basis size (0: max(2N+1, N+20))")
    ("json", po::bool_switch(), "print JSON instead of a table")
    ("vtk", po::value<std::string>(), "write mode shapes to this legacy .vtk file (ParaView)")
    ("quiet,q", po::bool_switch(), "no progress output");
  auto vm = parse(argc, argv, fem_modal_usage, opts, {});
  if (!vm) return std::nullopt;
  if (!vm->count("mesh")) throw config::ConfigError("--mesh FILE is required");
  if (!vm->count("material")) throw config::ConfigError("--material E,nu,rho is required (no default material)");
  if (!vm->count("fix") && !vm->count("bearing"))
    throw config::ConfigError("--fix SET or --bearing SET is required (a free body has rigid modes at 0 Hz)");
  if (vm->count("bearing") != vm->count("bearing-stiffness"))
    throw config::ConfigError("--bearing and --bearing-stiffness go together");
  return vm;
}

/// K and M with the --fix sets clamped and the --bearing springs added.
sim::fem::SystemMatrices assemble_modal_system(const po::variables_map& vm, const sim::fem::Mesh& mesh,
                                       const sim::fem::Material& material, Progress& progress) {
  std::vector<int> fixed;
  if (vm.count("fix"))
    for (const auto& name : split_list(vm["fix"].as<std::string>(), "--fix")) {
      const auto& s = mesh.node_set(name);
      fixed.insert(fixed.end(), s.begin(), s.end());
    }
  auto sys = sim::fem::assemble(mesh, material, sim::fem::DofMap::fix_nodes(mesh.node_count(), fixed),
                                [&](std::size_t i, std::size_t n) {
                                  progress.update("assembling " + std::to_string(i) + "/" + std::to_string(n));
                                });
  if (vm.count("bearing")) {
    const auto k = number_list(vm["bearing-stiffness"].as<std::string>(), "--bearing-stiffness");
    if (k.size() != 2) throw config::ConfigError("--bearing-stiffness: expected KR,KA [N/m]");
    sim::fem::add_springs(sys, sim::fem::bearing_springs(mesh, mesh.node_set(vm["bearing"].as<std::string>()), k[0], k[1]));
  }
  return sys;
}

/// Wall-clock seconds of each stage, for the report.
struct ModalTimes {
  double read_s, assemble_s, total_s;
};

/// --vtk: one node field per mode, named mode_<i>_<f>Hz.
void write_mode_vtk(const std::string& file, const sim::fem::Mesh& mesh, const sim::fem::SystemMatrices& sys,
                    const sim::fem::ModalResult& r, int modes) {
  std::vector<sim::fem::NodeField> fields;
  for (int i = 0; i < modes; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "mode_%d_%.1fHz", i + 1, r.frequencies_hz[i]);
    fields.push_back({name, sys.dofs.expand(r.shapes.col(i))});
  }
  sim::fem::write_vtk(mesh, fields, file);
}

nlohmann::json modal_json(const sim::fem::Mesh& mesh, const sim::fem::Material& material, const sim::fem::SystemMatrices& sys,
                          const sim::fem::ModalResult& r, int modes, const ModalTimes& t) {
  static const char* dir[6] = {"x", "y", "z", "rx", "ry", "rz"};
  nlohmann::json j;
  j["mesh"] = {{"file", mesh.source}, {"element_type", sim::fem::element_type_name(mesh.type)},
               {"nodes", mesh.node_count()}, {"elements", mesh.element_count()},
               {"free_dofs", sys.dofs.free_count()}};
  j["material"] = {{"youngs_modulus_pa", material.youngs_modulus_pa}, {"poisson_ratio", material.poisson_ratio},
                   {"density_kg_per_m3", material.density_kg_per_m3}};
  j["modes"] = nlohmann::json::array();
  for (int i = 0; i < modes; ++i) {
    nlohmann::json m{{"mode", i + 1}, {"frequency_hz", r.frequencies_hz[i]},
                     {"eigenvalue_rad2_per_s2", r.eigenvalues_rad2_per_s2[i]}};
    for (int d = 0; d < 6; ++d) m["effective_mass"][dir[d]] = r.effective_mass(i, d);
    j["modes"].push_back(m);
  }
  for (int d = 0; d < 6; ++d) j["total_mass"][dir[d]] = r.total_mass[d];
  j["effective_mass_unit"] = "kg (x, y, z), kg m^2 (rx, ry, rz about the origin)";
  j["timing_s"] = {{"read", t.read_s}, {"assemble", t.assemble_s}, {"factor", r.factor_seconds},
                   {"lanczos", r.lanczos_seconds}, {"total", t.total_s}};
  return j;
}

void print_modal_table(const sim::fem::Mesh& mesh, const sim::fem::SystemMatrices& sys, const sim::fem::ModalResult& r,
                       int modes, const ModalTimes& t) {
  std::printf("%s: %zu nodes, %zu %s elements, %zu free DOF\n", mesh.source.c_str(), mesh.node_count(),
              mesh.element_count(), sim::fem::element_type_name(mesh.type), sys.dofs.free_count());
  std::printf("times [s]: read %.2f, assemble %.2f, factor %.2f, Lanczos %.2f (%d restarts, %d solves), total %.2f\n",
              t.read_s, t.assemble_s, r.factor_seconds, r.lanczos_seconds, r.iterations, r.operations, t.total_s);
  std::printf("%5s %14s %9s %9s %9s\n", "mode", "frequency_hz", "m_eff_x", "m_eff_y", "m_eff_z");
  for (int i = 0; i < modes; ++i)
    std::printf("%5d %14.4f %8.2f%% %8.2f%% %8.2f%%\n", i + 1, r.frequencies_hz[i],
                100 * r.effective_mass(i, 0) / r.total_mass[0], 100 * r.effective_mass(i, 1) / r.total_mass[1],
                100 * r.effective_mass(i, 2) / r.total_mass[2]);
}

int run_fem_modal(int argc, char** argv) {
  const auto vm = parse_fem_modal_options(argc, argv);
  if (!vm) return 0;
  const auto material = parse_material((*vm)["material"].as<std::string>());
  const int modes = (*vm)["modes"].as<int>();
  if (modes < 1) throw config::ConfigError("--modes " + std::to_string(modes) + ": must be >= 1");

  Progress progress(!(*vm)["quiet"].as<bool>());
  ModalTimes t{};
  const auto t0 = Clock::now();
  progress.update("reading mesh");
  const auto mesh = sim::fem::read_mesh((*vm)["mesh"].as<std::string>());
  t.read_s = since(t0);
  const auto t1 = Clock::now();
  const auto sys = assemble_modal_system(*vm, mesh, material, progress);
  t.assemble_s = since(t1);
  sim::fem::ModalOptions opt;
  opt.modes = modes;
  opt.solver = sim::fem::linear_solver_from_name((*vm)["solver"].as<std::string>());
  opt.tolerance = (*vm)["tolerance"].as<double>();
  opt.subspace = (*vm)["subspace"].as<int>();
  progress.update("solving " + std::to_string(modes) + " modes (" + std::to_string(sys.dofs.free_count()) + " DOF)");
  const auto r = sim::fem::solve_modes(sys, mesh, opt);
  progress.done();
  t.total_s = since(t0);

  if (vm->count("vtk")) write_mode_vtk((*vm)["vtk"].as<std::string>(), mesh, sys, r, modes);
  if ((*vm)["json"].as<bool>())
    std::cout << modal_json(mesh, material, sys, r, modes, t).dump(2) << "\n";
  else
    print_modal_table(mesh, sys, r, modes, t);
  return 0;
}

int run_fem_mesh(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig fem mesh --gear CONFIG.json --out FILE (.msh|.inp) [--size H_M] [--element tet4|tet10]\n\n"
      "Meshes the parametric spur gear body of CONFIG.json (docs/fem.md; e.g. config/fem/paper-gear.json)\n"
      "with Gmsh: named sets bore, rim, cavity_<i> and the volume gear. .msh is Gmsh's v4.1 file,\n"
      ".inp the Abaqus/CalculiX deck (C3D4/C3D10, ELSET body, one NSET per named set).";
  po::options_description opts;
  opts.add_options()
    ("gear", po::value<std::string>(), "gear body description (JSON)")
    ("out", po::value<std::string>(), "output mesh file (.msh or .inp)")
    ("size", po::value<double>(), "largest element size [m] (replaces mesh.size_m)")
    ("element", po::value<std::string>(), "tet4 | tet10 (replaces mesh.element)")
    ("quiet,q", po::bool_switch(), "no progress output");
  auto vm = parse(argc, argv, usage, opts, {});
  if (!vm) return 0;
  if (!vm->count("gear")) throw config::ConfigError("--gear CONFIG.json is required");
  if (!vm->count("out")) throw config::ConfigError("--out FILE (.msh|.inp) is required");
  const std::filesystem::path out = (*vm)["out"].as<std::string>();
  const std::string ext = out.extension().string();
  if (ext != ".msh" && ext != ".inp") throw config::ConfigError("--out " + out.string() + ": expected a .msh or .inp file");
  auto spec = sim::fem::load_gear_body((*vm)["gear"].as<std::string>());
  if (vm->count("size")) {
    spec.mesh_size_m = (*vm)["size"].as<double>();
    if (!(spec.mesh_size_m > 0)) throw config::ConfigError("--size " + std::to_string(spec.mesh_size_m) + ": must be > 0");
  }
  if (vm->count("element")) {
    const auto e = (*vm)["element"].as<std::string>();
    if (e != "tet4" && e != "tet10") throw config::ConfigError("--element " + e + ": expected tet4 or tet10");
    spec.element = e == "tet4" ? sim::fem::ElementType::tet4 : sim::fem::ElementType::tet10;
  }
  Progress progress(!(*vm)["quiet"].as<bool>());
  progress.update("meshing the gear body (size " + std::to_string(spec.mesh_size_m) + " m)");
  const auto t0 = Clock::now();
  const auto mesh = sim::fem::make_gear_body_mesh(spec, ext == ".msh" ? out : std::filesystem::path{});
  if (ext == ".inp") sim::fem::write_inp(mesh, out);
  progress.done();
  std::printf("%s: %zu nodes, %zu %s elements, volume %.6e m^3 (analytic %.6e), sets:", out.string().c_str(),
              mesh.node_count(), mesh.element_count(), sim::fem::element_type_name(mesh.type), sim::fem::volume_m3(mesh),
              spec.volume_m3());
  for (const auto& [name, nodes] : mesh.node_sets) std::printf(" %s(%zu)", name.c_str(), nodes.size());
  std::printf(" [%.1f s]\n", since(t0));
  return 0;
}

int run_fem_surface(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig fem surface --mesh FILE (.msh|.inp) --set NAME --out WALL.stl [--ids MAP.csv]\n\n"
      "Writes the boundary faces on node set NAME (e.g. cavity_0) as an ASCII STL, facets in\n"
      "element-id order with normals into the cavity, and the ID map CSV\n"
      "element_id,triangle,volume_element,face,node_1..node_N (default: WALL.ids.csv) that ties\n"
      "each DEM wall triangle to its FEM face nodes (docs/fem.md).";
  po::options_description opts;
  opts.add_options()
    ("mesh", po::value<std::string>(), "volume mesh (.msh Gmsh v4, .inp Abaqus/CalculiX)")
    ("set", po::value<std::string>(), "node set of the wall (e.g. cavity_0)")
    ("out", po::value<std::string>(), "output STL")
    ("ids", po::value<std::string>(), "output ID map CSV (default: <out without .stl>.ids.csv)");
  auto vm = parse(argc, argv, usage, opts, {});
  if (!vm) return 0;
  for (const char* k : {"mesh", "set", "out"})
    if (!vm->count(k)) throw config::ConfigError(std::string("--") + k + " is required");
  const std::filesystem::path stl = (*vm)["out"].as<std::string>();
  std::filesystem::path ids = stl;
  ids.replace_extension(".ids.csv");
  if (vm->count("ids")) ids = (*vm)["ids"].as<std::string>();
  const auto mesh = sim::fem::read_mesh((*vm)["mesh"].as<std::string>());
  const std::string set = (*vm)["set"].as<std::string>();
  const auto surface = sim::fem::extract_wall_surface(mesh, set);
  sim::fem::write_wall_stl(surface, set, stl, ids, mesh);
  double area = 0;
  for (const auto& t : surface.wall.triangles) {
    const auto& v = surface.wall.vertices_m;
    area += 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).norm();
  }
  std::printf("%s: %zu triangles (%d-node faces), %zu vertices, area %.6e m^2; ID map %s\n", stl.string().c_str(),
              surface.wall.triangles.size(), surface.nodes_per_face, surface.wall.vertices_m.size(), area,
              ids.string().c_str());
  return 0;
}

}  // namespace

int run_fem(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig fem <action> [options]   (pdrig fem <action> --help)\n\n"
      "actions:\n"
      "  modal     natural frequencies and mode shapes of a mesh\n"
      "  mesh      mesh the parametric gear body of a JSON description\n"
      "  surface   cavity wall of a mesh as STL plus the DEM/FEM element-ID map\n";
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::cout << usage;
    return argc < 2 ? 2 : 0;
  }
  const std::string action = argv[1];
  if (action == "modal") return run_fem_modal(argc - 1, argv + 1);
  if (action == "mesh") return run_fem_mesh(argc - 1, argv + 1);
  if (action == "surface") return run_fem_surface(argc - 1, argv + 1);
  throw config::ConfigError("fem: unknown action '" + action + "'\n" + usage);
}

}  // namespace pdrig::app
