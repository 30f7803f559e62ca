#include "daq/formats/channel_groups.hpp"

#include <cassert>

#include "config/params.hpp"
#include "daq/formats/import_common.hpp"
#include "daq/formats/open_file.hpp"

namespace pdrig::daq {

namespace {

/// Delivers some columns of a source that reads every channel of the file.
class ColumnSelection final : public SampleSource {
 public:
  ColumnSelection(std::unique_ptr<SampleSource> all, const ChannelGroup& g)
      : all_(std::move(all)), columns_(g.columns), n_all_(all_->info().axes.size()) {
    info_ = all_->info();
    info_.axes = g.axes;
    info_.channels.clear();
    for (std::size_t c : columns_) info_.channels.push_back(all_->info().channels.at(c));
  }
  const SourceInfo& info() const override { return info_; }
  std::size_t read(std::span<float> out) override {
    const std::size_t n = columns_.size();
    assert(out.size() % n == 0);
    buffer_.resize(out.size() / n * n_all_);
    const std::size_t frames = all_->read(buffer_);
    for (std::size_t f = 0; f < frames; ++f)
      for (std::size_t a = 0; a < n; ++a) out[f * n + a] = buffer_[f * n_all_ + columns_[a]];
    return frames;
  }

 private:
  std::unique_ptr<SampleSource> all_;
  std::vector<std::size_t> columns_;
  std::size_t n_all_;
  std::vector<float> buffer_;
  SourceInfo info_;
};

std::unique_ptr<SampleSource> open_one(const std::filesystem::path& file, const ImportOptions& o) {
  auto src = open_recorded_file(file, o);
  if (!src) throw FormatError(file.string() + ": an HDF5 session cannot be split into channel groups");
  return src;
}

std::vector<ChannelGroup> explicit_groups(const ImportOptions& opts) {
  if (!opts.axis_groups.empty() && opts.axis_groups.size() != opts.channel_groups.size())
    throw config::ConfigError("--axes gives " + std::to_string(opts.axis_groups.size()) +
                              " groups for " + std::to_string(opts.channel_groups.size()) +
                              " --channels groups; separate both with '/' the same way");
  std::vector<ChannelGroup> out;
  for (std::size_t g = 0; g < opts.channel_groups.size(); ++g) {
    ChannelGroup group;
    group.opts = opts;
    group.opts.channel_groups.clear();
    group.opts.axis_groups.clear();
    group.opts.channels = opts.channel_groups[g];
    if (group.opts.channels.empty())
      throw config::ConfigError("--channels group " + std::to_string(g + 1) + " is empty");
    group.opts.axes = opts.axis_groups.empty() ? std::vector<std::string>{} : opts.axis_groups[g];
    out.push_back(std::move(group));
  }
  return out;
}

}  // namespace

std::vector<std::size_t> automatic_group_sizes(std::size_t n) {
  if (n <= detail::max_channels) return {n};
  const std::size_t k = (n + detail::max_channels - 1) / detail::max_channels;
  std::vector<std::size_t> sizes(k, n / k);
  for (std::size_t g = 0; g < n % k; ++g) ++sizes[g];
  return sizes;
}

std::vector<ChannelGroup> plan_channel_groups(const std::filesystem::path& file,
                                              const ImportOptions& opts) {
  if (opts.channel_groups.size() == 1 && opts.axis_groups.size() <= 1) {
    ImportOptions one = opts;
    one.channels = opts.channel_groups[0];
    if (!opts.axis_groups.empty()) one.axes = opts.axis_groups[0];
    one.channel_groups.clear();
    one.axis_groups.clear();
    return {ChannelGroup{one, {}, {}}};
  }
  if (!opts.channel_groups.empty()) return explicit_groups(opts);
  if (!opts.channels.empty()) return {ChannelGroup{opts, {}, {}}};

  ImportOptions all = opts;
  all.all_channels = true;
  all.axes.clear();
  const std::size_t n = open_one(file, all)->info().channels.size();
  const std::vector<std::size_t> sizes = automatic_group_sizes(n);
  if (sizes.size() == 1) return {ChannelGroup{opts, {}, {}}};
  if (!opts.axes.empty() && opts.axis_groups.empty())
    throw config::ConfigError("--axes " + detail::join(opts.axes, ",") + ": " + file.string() +
                              " has " + std::to_string(n) + " channels, read as " +
                              std::to_string(sizes.size()) +
                              " sensors; give the axes per group, separated by '/'");
  if (!opts.axis_groups.empty() && opts.axis_groups.size() != sizes.size())
    throw config::ConfigError("--axes gives " + std::to_string(opts.axis_groups.size()) +
                              " groups, but " + file.string() + " splits into " +
                              std::to_string(sizes.size()) + " sensors");
  static const char* const xyz[] = {"x", "y", "z"};
  std::vector<ChannelGroup> out;
  std::size_t next = 0;
  for (std::size_t g = 0; g < sizes.size(); ++g) {
    ChannelGroup group{all, {}, {}};
    for (std::size_t a = 0; a < sizes[g]; ++a) group.columns.push_back(next++);
    if (opts.axis_groups.empty()) {
      group.axes.assign(xyz, xyz + sizes[g]);
    } else {
      group.axes = opts.axis_groups[g];
      if (group.axes.size() != sizes[g])
        throw config::ConfigError("--axes group " + std::to_string(g + 1) + " names " +
                                  std::to_string(group.axes.size()) + " axes for " +
                                  std::to_string(sizes[g]) + " channels");
    }
    out.push_back(std::move(group));
  }
  return out;
}

std::unique_ptr<SampleSource> open_channel_group(const std::filesystem::path& file,
                                                 const ChannelGroup& group) {
  auto src = open_one(file, group.opts);
  if (group.columns.empty()) return src;
  return std::make_unique<ColumnSelection>(std::move(src), group);
}

}  // namespace pdrig::daq
