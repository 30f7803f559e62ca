#include "daq/session_convert.hpp"

#include <vector>

#include "daq/recording_writer.hpp"

namespace pdrig::daq {

ConvertSummary convert_session(const SessionInput& input, const std::filesystem::path& out,
                               const std::function<void(std::size_t, std::int64_t)>& progress) {
  const SessionInfo& s = input.info;
  RecordingWriter w(out, s);
  std::vector<std::size_t> index;
  for (const auto& sensor : s.sensors) index.push_back(w.add_sensor(sensor));
  auto sensor_of = [&](const std::string& id) {
    for (std::size_t i = 0; i < s.sensors.size(); ++i)
      if (s.sensors[i].id == id) return i;
    throw FormatError(input.origin.string() + ": run refers to unknown sensor '" + id + "'");
  };

  // Where each run's samples land, to move gap markers along with them.
  struct Moved {
    std::size_t sensor;
    std::int64_t old_first, count, new_first;
  };
  std::vector<Moved> moved;

  ConvertSummary sum;
  std::vector<float> block;
  for (std::size_t r = 0; r < s.runs.size(); ++r) {
    RunInfo run = s.runs[r];
    const std::size_t si = sensor_of(run.sensor_id);
    auto src = input.open_run(r);
    const std::size_t n_axes = src->info().axes.size();
    if (n_axes != s.sensors[si].axes.size())
      throw FormatError(src->info().origin + ": " + std::to_string(n_axes) +
                        " axes, but sensor " + run.sensor_id + " has " +
                        std::to_string(s.sensors[si].axes.size()));
    block.resize(8192 * n_axes);
    run.first_sample = w.frames(index[si]);
    std::size_t n;
    while ((n = src->read(block)) > 0) {
      w.append(index[si], std::span<const float>(block.data(), n * n_axes));
      if (progress) progress(r, w.frames(index[si]) - run.first_sample);
    }
    run.sample_count = w.frames(index[si]) - run.first_sample;
    if (run.sample_count == 0) throw FormatError(src->info().origin + ": holds no samples");
    sum.frames += run.sample_count;
    moved.push_back({si, s.runs[r].first_sample, run.sample_count, run.first_sample});
    w.add_run(run);
  }
  // Gap markers of HDF5 input refer to its own sample numbering; a gap lying inside a
  // run (or at its end) moves with the run. Raw files carry no gaps.
  for (std::size_t i = 0; i < s.gaps.size() && i < index.size(); ++i)
    for (Gap g : s.gaps[i])
      for (const Moved& m : moved)
        if (m.sensor == i && g.sample_index >= m.old_first && g.sample_index <= m.old_first + m.count) {
          g.sample_index += m.new_first - m.old_first;
          w.add_gap(index[i], g);
          break;
        }
  w.commit();
  sum.runs = s.runs.size();
  sum.bytes = std::filesystem::file_size(out);
  return sum;
}

}  // namespace pdrig::daq
