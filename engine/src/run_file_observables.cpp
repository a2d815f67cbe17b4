#include "run_file_observables.hpp"

#include <algorithm>
#include <cmath>

#include "h5.hpp"

namespace dst {

using h5::Handle;

void WriteElement(hid_t parent, const std::string& name, const std::vector<long long>& step,
                  const std::vector<double>& time, const std::vector<double>& value,
                  const std::vector<hsize_t>& dims, Dimension value_dimension, const UnitLabeller& unit) {
  Handle g = h5::CreateGroup(parent, name);
  h5::WriteInts(g, "step", step);
  h5::WriteDoubles(g, "time", time);
  h5::WriteDoubles(g, "value", value, dims);
  unit(g, "step", Dimension::kNumber);
  unit(g, "time", Dimension::kTime);
  unit(g, "value", value_dimension);
}

namespace {

// The velocity profile over the samples from first_sample on, summed from the blocks
// that start there or later (a block straddling the cut is left out, so no transient
// sample is in it; the window is then up to kSamplesPerProfileBlock - 1 samples shorter).
struct MeasuredProfile {
  std::vector<double> sum, count;
  long long first_sample = -1;  // -1: no block inside the window
  long long samples = 0;
};
MeasuredProfile ProfileOfWindow(const RunArchive& a, std::size_t first_sample) {
  const std::size_t bins = a.velocity_profile_sum.size();
  const VelocityProfileBlocks& blocks = a.velocity_profile_blocks;
  MeasuredProfile out;
  out.sum.assign(bins, 0.0);
  out.count.assign(bins, 0.0);
  for (std::size_t k = 0; k < blocks.first_sample.size(); ++k) {
    if (blocks.first_sample[k] < static_cast<long long>(first_sample)) continue;
    if (out.first_sample < 0) out.first_sample = blocks.first_sample[k];
    for (std::size_t b = 0; b < bins; ++b) {
      out.sum[b] += blocks.sum[k * bins + b];
      out.count[b] += blocks.count[k * bins + b];
    }
  }
  if (out.first_sample >= 0) out.samples = static_cast<long long>(a.series.size()) - out.first_sample;
  return out;
}

void WriteVelocityProfileBlocks(hid_t obs, const RunArchive& a, const UnitLabeller& unit) {
  const VelocityProfileBlocks& blocks = a.velocity_profile_blocks;
  const std::size_t bins = a.velocity_profile_sum.size();
  std::vector<long long> step;
  std::vector<double> time, mean(blocks.sum.size(), 0.0);
  for (long long first : blocks.first_sample) {
    const auto at = static_cast<std::size_t>(first);
    step.push_back(at < a.series.size() ? a.series.step[at] : -1);
    time.push_back(at < a.series.size() ? a.series.time[at] : std::nan(""));
  }
  for (std::size_t i = 0; i < mean.size(); ++i) mean[i] = blocks.count[i] > 0 ? blocks.sum[i] / blocks.count[i] : 0.0;
  // An H5MD time-dependent element: one profile per block, at the block's first sample.
  WriteElement(obs, "velocity_profile_blocks", step, time, mean, {blocks.first_sample.size(), bins},
               Dimension::kVelocity, unit);
  Handle g = h5::OpenGroup(obs, "velocity_profile_blocks");
  h5::AttrInt(g, "samples_per_block", static_cast<long long>(kSamplesPerProfileBlock));
  h5::WriteInts(g, "first_sample", blocks.first_sample);
  h5::WriteDoubles(g, "sum", blocks.sum, {blocks.first_sample.size(), bins});
  h5::WriteDoubles(g, "count", blocks.count, {blocks.first_sample.size(), bins});
  unit(g, "first_sample", Dimension::kNumber);
  unit(g, "sum", Dimension::kVelocity);
  unit(g, "count", Dimension::kNumber);
}

}  // namespace

void WriteObservables(hid_t file, const RunArchive& a, const UnitLabeller& unit) {
  Handle obs = h5::CreateGroup(file, "observables");
  const Series& s = a.series;
  const std::vector<long long>& step = s.step;
  WriteElement(obs, "strain", step, s.time, s.strain, {}, ObservableDimension("strain"), unit);
  for (const auto& [name, values] : s.values)
    WriteElement(obs, name, step, s.time, values, {}, ObservableDimension(name), unit);
  // Time-independent H5MD elements (datasets, no step/time): the profile is one
  // average over the measured window once the run has a summary (the samples after
  // the transient, from the blocks), else over every sample so far; the group's
  // attributes name the samples averaged.
  Handle prof = h5::CreateGroup(obs, "velocity_profile");
  const bool measured = a.has_summary && !a.velocity_profile_blocks.first_sample.empty();
  MeasuredProfile window;
  if (measured) {
    const auto cut = std::lower_bound(s.strain.begin(), s.strain.end(), a.summary.transient_strain);
    window = ProfileOfWindow(a, static_cast<std::size_t>(cut - s.strain.begin()));
  } else {
    window = {a.velocity_profile_sum, a.velocity_profile_count, s.size() > 0 ? 0 : -1,
              static_cast<long long>(s.size())};
  }
  h5::AttrString(prof, "window", measured ? "measured" : "all_samples");
  h5::AttrInt(prof, "samples", window.samples);
  h5::AttrInts(prof, "step_range", window.samples > 0
                                       ? std::vector<long long>{step[static_cast<std::size_t>(window.first_sample)],
                                                                step.back()}
                                       : std::vector<long long>{-1, -1});
  std::vector<double> mean(window.sum.size(), 0.0), rel(mean.size());
  for (std::size_t b = 0; b < mean.size(); ++b) {
    mean[b] = window.count[b] > 0 ? window.sum[b] / window.count[b] : 0.0;
    rel[b] = (b + 0.5) / mean.size();
  }
  h5::WriteDoubles(prof, "relative_height", rel);
  h5::WriteDoubles(prof, "value", mean);
  h5::WriteDoubles(prof, "window_count", window.count);
  h5::WriteDoubles(prof, "sum", a.velocity_profile_sum);
  h5::WriteDoubles(prof, "count", a.velocity_profile_count);
  unit(prof, "relative_height", Dimension::kNumber);
  unit(prof, "value", Dimension::kVelocity);
  unit(prof, "sum", Dimension::kVelocity);
  unit(prof, "count", Dimension::kNumber);
  unit(prof, "window_count", Dimension::kNumber);
  WriteVelocityProfileBlocks(obs, a, unit);
}

void ReadObservables(hid_t file, RunArchive* a) {
  Handle obs = h5::OpenGroup(file, "observables");
  {
    Handle strain = h5::OpenGroup(obs, "strain");
    a->series.step = h5::ReadInts(strain, "step");
    a->series.time = h5::ReadDoubles(strain, "time");
    a->series.strain = h5::ReadDoubles(strain, "value");
  }
  H5G_info_t info;
  H5Gget_info(obs, &info);
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    char name[256];
    H5Lget_name_by_idx(obs, ".", H5_INDEX_NAME, H5_ITER_INC, k, name, sizeof name, H5P_DEFAULT);
    const std::string n = name;
    if (n == "strain" || n == "velocity_profile" || n == "velocity_profile_blocks") continue;
    Handle el = h5::OpenGroup(obs, n);
    a->series.values[n] = h5::ReadDoubles(el, "value");
  }
  {
    Handle prof = h5::OpenGroup(obs, "velocity_profile");
    a->velocity_profile_sum = h5::ReadDoubles(prof, "sum");
    a->velocity_profile_count = h5::ReadDoubles(prof, "count");
  }
  // Files written before the blocks existed have none: the resumed run starts them.
  if (H5Lexists(obs, "velocity_profile_blocks", H5P_DEFAULT) > 0) {
    Handle blocks = h5::OpenGroup(obs, "velocity_profile_blocks");
    a->velocity_profile_blocks.first_sample = h5::ReadInts(blocks, "first_sample");
    a->velocity_profile_blocks.sum = h5::ReadDoubles(blocks, "sum");
    a->velocity_profile_blocks.count = h5::ReadDoubles(blocks, "count");
  }
}

}  // namespace dst
