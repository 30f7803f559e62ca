// MPI distribution of a sweep (see sweep_runner.hpp). Only the main thread calls MPI
// (MPI_THREAD_FUNNELED): on rank 0 the main thread receives points while a second
// thread simulates rank 0's share.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unistd.h>

#include <mpi.h>

#include "app/sim_session.hpp"
#include "app/sweep_runner.hpp"

namespace pdrig::app {

namespace {

constexpr int kTagPoint = 1, kTagFailure = 2;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void send(int tag, std::int32_t index, const std::string& payload) {
  std::string msg(sizeof index, '\0');
  std::memcpy(msg.data(), &index, sizeof index);
  msg += payload;
  MPI_Send(msg.data(), static_cast<int>(msg.size()), MPI_BYTE, 0, tag, MPI_COMM_WORLD);
}

}  // namespace

MpiSweepOutcome run_points_mpi(const sim::SimCase& c, const SweepPlan& plan, const SweepRunOptions& o) {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MpiSweepOutcome out;
  MPI_Comm_rank(MPI_COMM_WORLD, &out.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &out.size);

  // Rank 0 decides what is left to do; a failure there reaches every rank.
  std::vector<std::int32_t> todo;
  std::string error;
  if (out.rank == 0) {
    try {
      const auto done = finished_points(plan);
      for (std::size_t i = 0; i < done.size(); ++i)
        if (!done[i]) todo.push_back(static_cast<std::int32_t>(i));
      std::printf("pdrig sweep: %zu of %zu points to simulate on %d MPI ranks (one point per rank at a time)\n",
                  todo.size(), plan.points.size(), out.size);
      std::fflush(stdout);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  std::int32_t n = error.empty() ? static_cast<std::int32_t>(todo.size()) : -1;
  MPI_Bcast(&n, 1, MPI_INT32_T, 0, MPI_COMM_WORLD);
  if (n < 0) {
    MPI_Finalize();
    throw std::runtime_error(out.rank == 0 ? error : "rank 0 could not read the point store");
  }
  todo.resize(static_cast<std::size_t>(n));
  MPI_Bcast(todo.data(), n, MPI_INT32_T, 0, MPI_COMM_WORLD);

  std::vector<std::size_t> mine;
  for (std::int32_t k = 0; k < n; ++k)
    if (k % out.size == out.rank) mine.push_back(static_cast<std::size_t>(todo[static_cast<std::size_t>(k)]));
  SweepRunOptions local = o;
  local.jobs = 1;

  if (out.rank == 0) {
    SweepFailures own;
    std::thread compute([&] { own = run_points_local(c, plan, mine, local); });
    const std::size_t expected = static_cast<std::size_t>(n) - mine.size();
    for (std::size_t got = 0; got < expected; ++got) {
      MPI_Status st;
      MPI_Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
      int bytes = 0;
      MPI_Get_count(&st, MPI_BYTE, &bytes);
      std::string msg(static_cast<std::size_t>(bytes), '\0');
      MPI_Recv(msg.data(), bytes, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      std::int32_t index = -1;
      std::memcpy(&index, msg.data(), sizeof index);
      const SweepPoint& p = plan.points.at(static_cast<std::size_t>(index));
      const std::string payload = msg.substr(sizeof index);
      if (st.MPI_TAG == kTagFailure) {
        out.failures.push_back(p.label + " (rank " + std::to_string(st.MPI_SOURCE) + "): " + payload);
        std::fprintf(stderr, "pdrig sweep: point %s failed on rank %d: %s\n", p.label.c_str(), st.MPI_SOURCE, payload.c_str());
        continue;
      }
      const auto partial = plan.dir / ("." + p.file.filename().string() + ".recv");
      {
        std::ofstream f(partial, std::ios::binary);
        f.write(payload.data(), static_cast<std::streamsize>(payload.size()));
        if (!f.flush()) throw std::runtime_error(partial.string() + ": cannot write the point from rank " + std::to_string(st.MPI_SOURCE));
      }
      std::filesystem::rename(partial, p.file);
      std::printf("  %s from rank %d stored\n", p.label.c_str(), st.MPI_SOURCE);
      std::fflush(stdout);
    }
    compute.join();
    out.failures.insert(out.failures.end(), own.begin(), own.end());
  } else {
    local.progress = false;
    const auto tmp = std::filesystem::temp_directory_path() /
                     ("pdrig-sweep-rank" + std::to_string(out.rank) + "-" + std::to_string(::getpid()));
    std::filesystem::create_directories(tmp);
    for (std::size_t i : mine) {
      const SweepPoint& p = plan.points[i];
      try {
        sim::PointResult r = sim::simulate_point(c, p.speed_rpm, p.filling_rate, local.threads_per_point);
        const auto file = tmp / p.file.filename();
        write_sim_session(file, c, {r}, "pdrig sweep");
        send(kTagPoint, static_cast<std::int32_t>(i), slurp(file));
        std::filesystem::remove(file);
      } catch (const std::exception& e) {
        send(kTagFailure, static_cast<std::int32_t>(i), e.what());
      }
    }
    std::error_code ec;
    std::filesystem::remove_all(tmp, ec);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  MPI_Finalize();
  return out;
}

}  // namespace pdrig::app
