// DEM throughput on the damper workload, pdrig beside LIGGGHTS in one run.
// Workload (bench/dem/damper_bench.json, the one case both codes run; liggghts_deck.py
// writes LIGGGHTS's deck from it): capped cylinder 70 x 130 mm (STL, 11,616 triangles) or
// its 10 mm periodic slice, 2 mm tungsten spheres from the settled bed (docs/datasets.md,
// "Benchmark inputs"), mesh orbiting the gear axis at 300 rpm (cavity centre at 0.10 m) plus
// 0.05 mm vibration along y at the 30-tooth mesh frequency, gravity -y, Hertz-Mindlin with
// history, e 0.5, mu 0.3, skin 0.4 mm, rigid-body initial velocities. Timed: nprod steps
// after nwarm.
// Prints particle-steps/s, contacts per particle, physical seconds per wall hour and peak
// RSS for pdrig at 1 and 2 threads and LIGGGHTS at 1 and 2 MPI ranks, and the ratios.
#include <omp.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/dem/contact/contact_law.hpp"
#include "sim/dem/contact/hertz_mindlin.hpp"
#include "sim/dem/engine.hpp"
#include "sim/dem/scenario.hpp"

namespace fs = std::filesystem;
using namespace pdrig::sim::dem;

namespace {

struct Args {
  std::string geom = "full";
  double stiffness = 1.0;
  double rpm = 300;
  int nwarm = 100, nprod = 300;
  bool liggghts = true;
  std::vector<int> threads{1, 2};
  int repeats = 1;
  bool checksum = false;
  double skin_m = 0;  // pdrig's Verlet skin (default: the case's; LIGGGHTS keeps the case's)
  int resort_interval = EngineOptions{}.resort_interval;  // pdrig's cell re-sort every N list builds
  int slice_copies = 1;  // pdrig: the slice's bed and mesh repeated along its periodic axis
  int steps_per_call = 0; // pdrig: the timed steps in calls of this many (0: one call), as the coupling's intervals
  fs::path case_file = fs::path(PDRIG_BENCH_DIR) / "damper_bench.json";
  fs::path data_dir = fs::path(PDRIG_SHARED_DIR) / "bench" / "liggghts";  // bed and STL
};

// The case both codes run (damper_bench.json), as pdrig's engine takes it.
struct BenchCase {
  nlohmann::json j;
  Material particle() const { return material("tungsten", j.at("particles")); }
  Material wall() const { return material("aluminium", j.at("walls")); }
  static Material material(const char* name, const nlohmann::json& m) {
    return {name, m.at("youngs_modulus_pa").get<double>(), m.at("poisson_ratio").get<double>(),
            m.at("density_kg_per_m3").get<double>()};
  }
  double number(const char* a, const char* b) const { return j.at(a).at(b).get<double>(); }
  Vec3 vec(const char* a, const char* b) const {
    const auto& v = j.at(a).at(b);
    return Vec3(v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>());
  }
};

BenchCase load_case(const fs::path& file) {
  std::ifstream in(file);
  if (!in) { std::fprintf(stderr, "%s: cannot open the benchmark case\n", file.c_str()); std::exit(2); }
  return {nlohmann::json::parse(in)};
}

struct Rate {
  double psteps_per_s = 0, contacts_per_particle = 0, rss_mb = 0;
  double psteps_per_cpu_s = 0;  // per second of this process's CPU time (pdrig only)
  long long builds = 0;
  double pairs_per_particle = 0, wall_contacts_per_particle = 0;  // pdrig: listed pairs (half list)
  unsigned long long checksum = 0;  // pdrig: FNV-1a of the final state's bits (--checksum)
  unsigned long long trajectory_checksum = 0;  // the same without the energies
};

// User + system CPU time of this process [s]: less sensitive than wall time to other jobs
// on a shared machine (for one thread it is the work itself; for two it includes spinning).
double cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The step at stiffness scale s: the case's (real stiffness) / sqrt(s), the Rayleigh time's scaling.
double dt_for(const BenchCase& c, double scale) {
  const double dt = c.j.at("time_step_s").get<double>();
  return scale == 1.0 ? dt : dt / std::sqrt(scale);
}

Rate run_pdrig(const Args& a, const BenchCase& c, int threads) {
  omp_set_num_threads(threads);
  MaterialTable mats;
  const int w = mats.add(c.particle());
  const int al = mats.add(c.wall());
  const PairCoefficients contact{c.number("contact", "restitution"), c.number("contact", "sliding_friction"),
                                  c.number("contact", "rolling_friction")};
  mats.set_pair(w, w, contact);
  mats.set_pair(w, al, contact);
  mats.set_stiffness_scale(a.stiffness);
  EngineOptions opt;
  opt.dt_s = dt_for(c, a.stiffness);
  opt.skin_m = a.skin_m > 0 ? a.skin_m : c.j.at("skin_m").get<double>();
  opt.resort_interval = a.resort_interval;
  opt.gravity_m_per_s2 = c.number("gravity", "magnitude_m_per_s2") * c.vec("gravity", "direction");
  // --slice-copies K: K slices end to end, one periodic slice K times as long: the same bed
  // and contacts per particle, K times the particles (the working set's size alone varies).
  constexpr double kSliceLength = 0.01;  // m, damper_bench.json's z_slice
  const int copies = a.geom == "slice" ? a.slice_copies : 1;
  if (a.geom == "slice") { opt.periodic_z = true; opt.z_lo_m = 0; opt.z_hi_m = kSliceLength * copies; }
  Engine eng(std::move(mats), make_contact_law("hertz_mindlin", pdrig::config::Params::from_json(nlohmann::json::object(), "bench")), opt);
  const WallMesh slice_mesh = load_stl(a.data_dir / ("damper_" + a.geom + ".stl"));
  WallMesh mesh;
  for (int k = 0; k < copies; ++k) {
    WallMesh m = slice_mesh;
    for (Vec3& v : m.vertices_m) v.z() += kSliceLength * k;
    for (int& e : m.element_ids) e += static_cast<int>(slice_mesh.size()) * k;
    mesh.append(m);
  }
  eng.set_walls(std::move(mesh), al);
  FrameMotion fm;
  fm.kind = FrameKind::inertial;
  fm.speed_rad_per_s = a.rpm * 2 * std::numbers::pi / 60;
  fm.vibration_amplitude_m = c.number("vibration", "amplitude_m");
  fm.vibration_frequency_hz = c.number("vibration", "teeth") * a.rpm / 60;
  fm.vibration_direction = c.vec("vibration", "direction");
  eng.set_frame(fm);
  const auto bed = read_liggghts_dump(a.data_dir / ("settled_" + a.geom + ".txt"), w);
  for (int k = 0; k < copies; ++k)
    for (auto p : bed) {
      p.position_m.z() += kSliceLength * k;
      p.velocity_m_per_s = Vec3(0, 0, fm.speed_rad_per_s).cross(p.position_m);
      eng.add_particle(p);
    }
  eng.step(a.nwarm);
  Rate r;
  const long long b0 = eng.stats().list_builds;
  const double c0 = cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  if (a.steps_per_call > 0)
    for (int done = 0; done < a.nprod; done += a.steps_per_call) eng.step(std::min(a.steps_per_call, a.nprod - done));
  else
    eng.step(a.nprod);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.psteps_per_cpu_s = eng.size() * static_cast<double>(a.nprod) / (cpu_s() - c0);
  r.psteps_per_s = eng.size() * static_cast<double>(a.nprod) / s;
  r.contacts_per_particle = 2.0 * eng.stats().pair_contacts / eng.size();
  r.builds = eng.stats().list_builds - b0;
  r.pairs_per_particle = static_cast<double>(eng.stats().neighbour_pairs) / eng.size();
  r.wall_contacts_per_particle = static_cast<double>(eng.stats().wall_contacts) / eng.size();
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  r.rss_mb = u.ru_maxrss / 1024.0;
  if (a.checksum) {
    // Bits of positions, velocities and spins in id order, and the energies: equal sums
    // mean bitwise equal runs (thread counts, code paths, before/after a change). The
    // trajectory checksum leaves the energies out: equal there and different in the full
    // one means that a change moved only the energy book.
    unsigned long long h = 1469598103934665603ull;
    auto mix = [&](double v) {
      unsigned long long b;
      std::memcpy(&b, &v, sizeof b);
      for (int k = 0; k < 8; ++k) { h ^= (b >> (8 * k)) & 0xff; h *= 1099511628211ull; }
    };
    std::vector<std::size_t> at(eng.size());
    for (std::size_t i = 0; i < eng.size(); ++i) at[eng.id(i)] = i;
    for (std::size_t i : at)
      for (int k = 0; k < 3; ++k) { mix(eng.position(i)[k]); mix(eng.velocity(i)[k]); mix(eng.omega(i)[k]); }
    r.trajectory_checksum = h;
    const Energies e = eng.energies();
    mix(e.dissipated_total_j());
    mix(e.elastic_j);
    r.checksum = h;
  }
  return r;
}

// LIGGGHTS from the same positions: the settled text becomes a data file, and the deck is
// written from the same case by liggghts_deck.py.
Rate run_liggghts(const Args& a, const BenchCase& c, int ranks, const fs::path& tmp, std::size_t* natoms) {
  const fs::path& src = a.data_dir;
  fs::create_directories(tmp);
  fs::copy_file(src / ("damper_" + a.geom + ".stl"), tmp / ("damper_" + a.geom + ".stl"), fs::copy_options::overwrite_existing);
  const fs::path data = tmp / ("settled_" + a.geom + ".data");
  if (!fs::exists(data)) {
    const auto parts = read_liggghts_dump(src / ("settled_" + a.geom + ".txt"), 0);
    std::ofstream o(data);
    o.precision(15);
    const auto& box = c.j.at("box_m");
    const auto& z = box.at(a.geom == "slice" ? "z_slice" : "z_full");
    o << "LIGGGHTS data from settled_" << a.geom << ".txt\n\n" << parts.size() << " atoms\n2 atom types\n\n"
      << box.at("x").at(0).get<double>() << ' ' << box.at("x").at(1).get<double>() << " xlo xhi\n"
      << box.at("y").at(0).get<double>() << ' ' << box.at("y").at(1).get<double>() << " ylo yhi\n"
      << z.at(0).get<double>() << ' ' << z.at(1).get<double>() << " zlo zhi\n\nAtoms\n\n";
    const double density = c.particle().density_kg_per_m3;
    for (std::size_t i = 0; i < parts.size(); ++i)
      o << i + 1 << " 1 " << 2 * parts[i].radius_m << ' ' << density << ' ' << parts[i].position_m.x() << ' ' << parts[i].position_m.y()
        << ' ' << parts[i].position_m.z() << '\n';
  }
  const std::string deck = "/usr/bin/python3 '" + (fs::path(PDRIG_BENCH_DIR) / "liggghts_deck.py").string() + "' '" +
                           a.case_file.string() + "' '" + (tmp / "in.prod").string() + "'";
  if (std::system(deck.c_str()) != 0) {
    std::fprintf(stderr, "liggghts_deck.py failed: %s\n", deck.c_str());
    return Rate{};
  }
  const std::string tag = a.geom + "_np" + std::to_string(ranks);
  const std::string bz = a.geom == "slice" ? "p" : "f";
  char es[32], dts[32];
  std::snprintf(es, sizeof es, "%g", a.stiffness);
  std::snprintf(dts, sizeof dts, "%.6g", dt_for(c, a.stiffness));
  const std::string cmd = "cd '" + tmp.string() + "' && mpirun --allow-run-as-root --bind-to core -np " +
                          std::to_string(ranks) + " sh -c \"/usr/bin/time -v -o mem_" + tag +
                          ".rank\\${OMPI_COMM_WORLD_RANK} liggghts -in in.prod -var geom " + a.geom + " -var stl damper_" +
                          a.geom + ".stl -var bz " + bz + " -var Es " + es + " -var dt " + dts + " -var rpm " +
                          std::to_string(static_cast<int>(a.rpm)) + " -var nwarm " + std::to_string(a.nwarm) +
                          " -var nprod " + std::to_string(a.nprod) + " -var px 1 -var py 1 -var pz " + std::to_string(ranks) +
                          " -log log_" + tag + "\" > out_" + tag + " 2>&1";
  Rate r;
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "liggghts failed: see %s/out_%s\n", tmp.c_str(), tag.c_str());
    return r;
  }
  std::ifstream log(tmp / ("log_" + tag));
  std::string line, last_loop;
  std::vector<double> cn;
  const std::regex loop("Loop time of ([0-9.eE+-]+) on .* for ([0-9]+) steps with ([0-9]+) atoms");
  std::smatch m;
  double loop_s = 0;
  std::string prev;
  while (std::getline(log, line)) {
    if (std::regex_search(line, m, loop)) {
      loop_s = std::stod(m[1]);
      *natoms = std::stoull(m[3]);
    }
    std::istringstream s(line);
    long step, atoms;
    double ke, cnm;
    if (s >> step >> atoms >> ke >> cnm) cn.push_back(cnm);
  }
  r.psteps_per_s = *natoms * static_cast<double>(a.nprod) / loop_s;
  r.contacts_per_particle = cn.empty() ? 0 : cn.back();
  for (int k = 0; k < ranks; ++k) {
    std::ifstream mem(tmp / ("mem_" + tag + ".rank" + std::to_string(k)));
    while (std::getline(mem, line))
      if (line.find("Maximum resident set size") != std::string::npos)
        r.rss_mb += std::stod(line.substr(line.find(':') + 1)) / 1024.0;
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) { std::fprintf(stderr, "%s needs a value\n", k.c_str()); std::exit(2); }
      return argv[++i];
    };
    if (k == "--geom") a.geom = next();
    else if (k == "--stiffness") a.stiffness = std::stod(next());
    else if (k == "--rpm") a.rpm = std::stod(next());
    else if (k == "--nwarm") a.nwarm = std::stoi(next());
    else if (k == "--nprod") a.nprod = std::stoi(next());
    else if (k == "--no-liggghts") a.liggghts = false;
    else if (k == "--checksum") a.checksum = true;
    else if (k == "--case") a.case_file = next();
    else if (k == "--data") a.data_dir = next();
    else if (k == "--skin") {
      a.skin_m = std::stod(next());
      if (!(a.skin_m > 0)) { std::fprintf(stderr, "--skin must be > 0 [m]\n"); return 2; }
    }
    else if (k == "--slice-copies") {
      a.slice_copies = std::stoi(next());
      if (a.slice_copies < 1) { std::fprintf(stderr, "--slice-copies must be >= 1\n"); return 2; }
    }
    else if (k == "--steps-per-call") {
      a.steps_per_call = std::stoi(next());
      if (a.steps_per_call < 1) { std::fprintf(stderr, "--steps-per-call must be >= 1\n"); return 2; }
    }
    else if (k == "--resort") {
      a.resort_interval = std::stoi(next());
      if (a.resort_interval < 0) { std::fprintf(stderr, "--resort must be >= 0 (0: never)\n"); return 2; }
    }
    else if (k == "--threads") {
      a.threads.clear();
      std::stringstream ss(next());
      for (std::string t; std::getline(ss, t, ',');) a.threads.push_back(std::stoi(t));
      for (int t : a.threads)
        if (t < 1) { std::fprintf(stderr, "--threads: counts must be >= 1\n"); return 2; }
    } else if (k == "--repeats") {
      a.repeats = std::stoi(next());
      if (a.repeats < 1) { std::fprintf(stderr, "--repeats must be >= 1\n"); return 2; }
    }
    else if (k == "--help" || k == "-h") {
      std::printf("usage: dem_bench [--geom full|slice] [--stiffness 1|0.01] [--rpm 300] [--nwarm 100] [--nprod 300] [--no-liggghts]\n"
                "                 [--threads 1,2] [--repeats 1] [--checksum] [--skin 4e-4] [--resort 20] [--case FILE] [--data DIR]\n"
                "                 [--slice-copies 1] [--steps-per-call K]\n"
                "Runs pdrig then LIGGGHTS at each core count, --repeats times in turn; prints every run,\n"
                "then per core count the median ratio pdrig/LIGGGHTS and its range over the repeats.\n"
                "--skin sets pdrig's Verlet skin [m] (LIGGGHTS keeps the case's, 0.4 mm).\n"
                "--resort N: pdrig re-sorts particles by cell every N list builds (0: never, file order).\n"
                "--slice-copies K (with --geom slice and --no-liggghts): pdrig runs K slices end to end as one\n"
                "periodic slice K times as long (K times the particles, the same bed): the rate against the working set.\n"
                "--steps-per-call K: pdrig's timed steps run as step(K) calls, as the coupled loop runs its\n"
                "intervals (5 DEM steps each in the study): the cost of a call's parallel region and rebalance.\n"
                "Not with --checksum (a call ends with a half kick, so the bits differ from one long call).\n"
                "--case: the workload both codes run (default bench/dem/damper_bench.json; LIGGGHTS's deck is\n"
                "written from it by bench/dem/liggghts_deck.py). --data: the folder with settled_{full,slice}.txt\n"
                "and damper_{full,slice}.stl (default ../shared/bench/liggghts beside the repository; docs/datasets.md).\n"
                "--checksum prints a hash of pdrig's final state (bitwise equality across thread counts and builds),\n"
                "and the hash of its positions, velocities and spins alone (equal there: only the energy book differs).\n");
      return 0;
    } else { std::fprintf(stderr, "unknown option %s\n", k.c_str()); return 2; }
  }
  if (a.steps_per_call > 0 && a.checksum) { std::fprintf(stderr, "--steps-per-call: not with --checksum\n"); return 2; }
  if (a.geom != "full" && a.geom != "slice") { std::fprintf(stderr, "--geom must be full or slice\n"); return 2; }
  if (a.slice_copies > 1 && (a.geom != "slice" || a.liggghts)) {
    std::fprintf(stderr, "--slice-copies needs --geom slice and --no-liggghts (LIGGGHTS runs the one slice)\n");
    return 2;
  }
  const BenchCase c = load_case(a.case_file);
  const fs::path tmp = fs::temp_directory_path() / ("pdrig-dem-bench-" + std::to_string(getpid()));
  const double dt = dt_for(c, a.stiffness);
  std::printf("workload: %s damper%s, E scale %g, dt %.3g s, %g rpm, nwarm %d, nprod %d (timed)\n", a.geom.c_str(),
              a.slice_copies > 1 ? (" x " + std::to_string(a.slice_copies) + " copies along z").c_str() : "",
              a.stiffness, dt, a.rpm, a.nwarm, a.nprod);
  std::printf("pdrig's pair contact kernel: %s (set PDRIG_DEM_KERNEL=reference|avx2|avx512 to choose)\n",
              hm_target_name(hm_target_chosen()));
  std::printf("%-10s %-8s %14s %12s %10s %10s\n", "code", "cores", "psteps/s", "contacts/p", "phys s/h", "RSS MB");
  const std::size_t nt = a.threads.size();
  std::vector<std::vector<double>> ratios(nt), prate(nt), lrate(nt);
  for (int rep = 0; rep < a.repeats; ++rep) {
    if (a.repeats > 1) std::printf("-- repeat %d of %d\n", rep + 1, a.repeats);
    for (std::size_t k = 0; k < nt; ++k) {
      const int t = a.threads[k];
      const Rate p = run_pdrig(a, c, t);
      std::printf("%-10s %-8d %14.3e %12.2f %10.4f %10.0f  (%lld list builds, %.3e psteps per CPU-s, %.2f listed pairs/p, %.3f wall contacts/p)\n",
                  "pdrig", t, p.psteps_per_s, p.contacts_per_particle,
                  p.psteps_per_s / (a.geom == "full" ? 63063 : 4853 * a.slice_copies) * dt * 3600, p.rss_mb, p.builds, p.psteps_per_cpu_s,
                  p.pairs_per_particle, p.wall_contacts_per_particle);
      if (a.checksum)
        std::printf("pdrig state checksum at %d thread(s): %016llx (trajectory alone: %016llx)\n", t, p.checksum,
                    p.trajectory_checksum);
      std::fflush(stdout);
      prate[k].push_back(p.psteps_per_s);
      if (!a.liggghts) continue;
      std::size_t n = 0;
      const Rate l = run_liggghts(a, c, t, tmp, &n);
      std::printf("%-10s %-8d %14.3e %12.2f %10.4f %10.0f\n", "liggghts", t, l.psteps_per_s, l.contacts_per_particle,
                  l.psteps_per_s / std::max<std::size_t>(n, 1) * dt * 3600, l.rss_mb);
      std::printf("ratio pdrig/liggghts at %d core(s): %.2f\n", t, p.psteps_per_s / l.psteps_per_s);
      std::fflush(stdout);
      lrate[k].push_back(l.psteps_per_s);
      ratios[k].push_back(p.psteps_per_s / l.psteps_per_s);
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
  };
  std::printf("summary over %d repeat(s): median [min, max]\n", a.repeats);
  for (std::size_t k = 0; k < nt; ++k) {
    std::printf("cores %d: pdrig %.3e [%.3e, %.3e] psteps/s", a.threads[k], median(prate[k]),
                *std::min_element(prate[k].begin(), prate[k].end()), *std::max_element(prate[k].begin(), prate[k].end()));
    if (a.liggghts)
      std::printf(", liggghts %.3e [%.3e, %.3e], ratio %.2f [%.2f, %.2f]", median(lrate[k]),
                  *std::min_element(lrate[k].begin(), lrate[k].end()), *std::max_element(lrate[k].begin(), lrate[k].end()),
                  median(ratios[k]), *std::min_element(ratios[k].begin(), ratios[k].end()),
                  *std::max_element(ratios[k].begin(), ratios[k].end()));
    std::printf("\n");
  }
  if (a.liggghts) fs::remove_all(tmp);
  std::printf("(pdrig RSS is the peak of this process over its runs; LIGGGHTS RSS summed over ranks)\n");
  return 0;
}
