// MAT export through libmatio: one struct variable per run, named run_NNNN after the
// run's number in the session, so MATLAB (load), scipy.io.loadmat (v5) and h5py
// (v7.3 is HDF5) all read it. Fields:
//   label, sensor_id, unit, axes, session_id (char); speed_rpm, filling_rate,
//   sample_rate_hz (double scalars, NaN when unknown);
//   acceleration  single [frames x axes], the recorded float32 samples exactly
//   time_s        double [frames x 1], k / sample_rate_hz (gaps: see docs/export.md)
// with spectra also
//   frequency_hz  double [bins x 1]; psd double [bins x axes] in psd_unit;
//   amplitude     double [bins x axes] in the sample unit.

#include <matio.h>

#include <memory>

#include "daq/export/session_export.hpp"

namespace pdrig::daq::exporters {

namespace {

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};

matvar_t* text_var(const std::string& s) {
  std::size_t dims[2] = {1, s.size()};
  return Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UTF8, 2, dims, const_cast<char*>(s.data()), 0);
}

matvar_t* scalar_var(double v) {
  std::size_t dims[2] = {1, 1};
  return Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &v, 0);
}

/// Column-major [rows x cols] from per-column vectors.
matvar_t* matrix_var(const std::vector<std::vector<double>>& columns) {
  const std::size_t rows = columns.empty() ? 0 : columns[0].size();
  std::vector<double> data;
  data.reserve(rows * columns.size());
  for (const auto& c : columns) data.insert(data.end(), c.begin(), c.end());
  std::size_t dims[2] = {rows, columns.size()};
  return Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data.data(), 0);
}

matvar_t* run_struct(const SessionInfo& s, const ExportRun& r) {
  std::vector<const char*> fields = {"label", "sensor_id", "unit", "axes", "session_id",
                                     "speed_rpm", "filling_rate", "sample_rate_hz",
                                     "acceleration", "time_s"};
  if (r.has_spectra)
    for (const char* f : {"frequency_hz", "psd", "psd_unit", "amplitude"}) fields.push_back(f);
  std::size_t one[2] = {1, 1};
  const std::string name = "run_" + std::string(4 - std::min<std::size_t>(4, std::to_string(r.index).size()), '0') +
                           std::to_string(r.index);
  matvar_t* st = Mat_VarCreateStruct(name.c_str(), 2, one, fields.data(),
                                     static_cast<unsigned>(fields.size()));
  if (!st) throw FormatError("matio: cannot create struct " + name);
  auto set = [&](const char* field, matvar_t* v) {
    if (!v) throw FormatError("matio: cannot create field " + std::string(field) + " of " + name);
    Mat_VarSetStructFieldByName(st, field, 0, v);
  };
  std::string axes;
  for (const auto& a : r.sensor->axes) {
    if (!axes.empty()) axes += ',';
    axes += a;
  }
  set("label", text_var(r.run.label));
  set("sensor_id", text_var(r.sensor->id));
  set("unit", text_var(r.sensor->unit));
  set("axes", text_var(axes));
  set("session_id", text_var(s.session_id));
  set("speed_rpm", scalar_var(r.run.speed_rpm));
  set("filling_rate", scalar_var(r.run.filling_rate));
  set("sample_rate_hz", scalar_var(r.sensor->sample_rate_hz));
  const std::size_t n_axes = r.sensor->axes.size();
  std::vector<float> columns(r.frames * n_axes);
  for (std::size_t k = 0; k < r.frames; ++k)
    for (std::size_t a = 0; a < n_axes; ++a) columns[a * r.frames + k] = r.samples[k * n_axes + a];
  std::size_t dims[2] = {r.frames, n_axes};
  set("acceleration", Mat_VarCreate(nullptr, MAT_C_SINGLE, MAT_T_SINGLE, 2, dims, columns.data(), 0));
  std::vector<double> t(r.frames);
  for (std::size_t k = 0; k < r.frames; ++k) t[k] = static_cast<double>(k) / r.sensor->sample_rate_hz;
  set("time_s", matrix_var({t}));
  if (r.has_spectra) {
    set("frequency_hz", matrix_var({r.frequency_hz}));
    set("psd", matrix_var(r.psd));
    set("psd_unit", text_var(r.psd_unit));
    set("amplitude", matrix_var(r.amplitude));
  }
  return st;
}

}  // namespace

void write_mat(const SessionInfo& s, const std::vector<ExportRun>& runs,
               const std::filesystem::path& path, const std::string& version) {
  const mat_ft ft = version == "v7.3" ? MAT_FT_MAT73 : MAT_FT_MAT5;
  std::unique_ptr<mat_t, MatCloser> mat(Mat_CreateVer(path.c_str(), nullptr, ft));
  if (!mat) throw FormatError(path.string() + ": matio cannot create a MAT " + version + " file");
  for (const ExportRun& r : runs) {
    matvar_t* st = run_struct(s, r);
    const int rc = Mat_VarWrite(mat.get(), st, version == "v7.3" ? MAT_COMPRESSION_NONE : MAT_COMPRESSION_ZLIB);
    Mat_VarFree(st);
    if (rc != 0) throw FormatError(path.string() + ": matio failed writing run " + r.run.label);
  }
}

}  // namespace pdrig::daq::exporters
