#include "burrow/track/track_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <regex>

#include "burrow/error.h"
#include "burrow/io/volume_io.h"
#include "burrow/track/frame_image.h"
#include "burrow/track/moved_grains.h"
#include "burrow/track/reference_model.h"

namespace burrow::track {

namespace fs = std::filesystem;

namespace {

bool matches(std::string_view pattern, std::string_view name) {
  // Iterative wildcard match with backtracking to the last '*'.
  std::size_t p = 0, n = 0, star = std::string_view::npos, mark = 0;
  while (n < name.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == name[n])) {
      ++p;
      ++n;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = n;
    } else if (star != std::string_view::npos) {
      p = star + 1;
      n = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*')
    ++p;
  return p == pattern.size();
}

bool is_volume_file(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".tif" || ext == ".tiff" || ext == ".raw" || ext == ".h5" || ext == ".hdf5";
}

std::optional<std::int32_t> last_number(const std::string& stem) {
  static const std::regex digits("[0-9]+");
  std::optional<std::int32_t> last;
  for (auto it = std::sregex_iterator(stem.begin(), stem.end(), digits);
       it != std::sregex_iterator(); ++it)
    if (it->str().size() <= 9)
      last = std::stoi(it->str());
  return last;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

FrameSeries find_frames(const fs::path& folder_or_pattern) {
  std::error_code ec;
  fs::path folder = folder_or_pattern;
  std::string pattern = "*";
  if (!fs::is_directory(folder_or_pattern, ec)) {
    folder =
        folder_or_pattern.parent_path().empty() ? fs::path(".") : folder_or_pattern.parent_path();
    pattern = folder_or_pattern.filename().string();
    if (!fs::is_directory(folder, ec))
      throw FileError("'" + folder_or_pattern.string() + "': no such folder");
  }
  std::map<std::int32_t, fs::path> by_index;
  std::vector<fs::path> entries;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    entries.push_back(entry.path());
  if (ec)
    throw FileError("'" + folder.string() + "': cannot list the folder (" + ec.message() + ")");
  std::sort(entries.begin(), entries.end());
  for (const fs::path& path : entries) {
    const std::string name = path.filename().string();
    if (!is_volume_file(path) || !matches(pattern, name) || name.find(".tmp") != std::string::npos)
      continue;
    const auto index = last_number(path.stem().string());
    if (!index)
      continue;
    if (const auto [it, fresh] = by_index.emplace(*index, path); !fresh)
      throw FileError("'" + it->second.string() + "' and '" + path.string() + "': both are frame " +
                      std::to_string(*index) + "; expected one file per frame");
  }
  if (by_index.empty())
    throw FileError("'" + folder_or_pattern.string() +
                    "': no frame files (expected .tif/.tiff/.raw/.h5 files with the frame number "
                    "in their names, such as frame-001.tif)");
  FrameSeries series;
  for (const auto& [index, path] : by_index)
    series.frames.push_back({index, path});
  for (std::int32_t i = 1; i < series.frames.back().index; ++i)
    if (!by_index.contains(i))
      series.missing.push_back(i);
  return series;
}

TrackResult run_track_stage(const Project& project, const FrameSeries& series,
                            const Parameters& parameters, const TrackOptions& options,
                            Progress progress) {
  const auto start = std::chrono::steady_clock::now();
  if (project.grains.size() == 0)
    throw ParameterError("the project has no grains; run burrow-cli segment (or import) first");
  if (series.frames.empty())
    throw ParameterError("no frames to track");
  // The frames are registered against a model of the grains: without shapes (a project
  // made from removal data) there is nothing to register against.
  if (project.avatars.size() == 0 &&
      std::none_of(project.grains.equivalent_radius.begin(), project.grains.equivalent_radius.end(),
                   [](double r) { return r > 0; }))
    throw ParameterError(
        "the project's grains have no shapes (no avatars and no radii: made from removal data?); "
        "tracking registers each frame against the segmented grains, so it needs a project "
        "segmented from the first scan");
  TrackResult result;
  result.missing_frames = series.missing;

  // The first frame's voxel size sets the lattice of the reference model.
  const io::VolumeInfo first = io::probe_volume(series.frames.front().path);
  double voxel = first.spacing ? (*first.spacing)[0] : 0;
  if (options.voxel_size_mm)
    voxel = *options.voxel_size_mm * 1e-3;
  if (!(voxel > 0))
    throw ParameterError("'" + series.frames.front().path.string() +
                         "': the file does not say its voxel size; give --voxel-size MM");

  ReferenceOptions reference_options;
  reference_options.spacing = voxel;
  reference_options.core_erosion = double(parameters.removal.core_erosion_voxels) * voxel;
  reference_options.container = project.container;
  const ReferenceModel model = build_reference_model(
      project.grains, project.avatars, reference_options, progress.sub_range(0, 0.08));
  result.grains_as_spheres = model.grains_as_spheres;
  result.grains_with_thin_core = model.grains_with_thin_core;
  const ReferencePyramid pyramid = make_reference_pyramid(model, options.registration);

  std::vector<std::vector<float>> normalised;
  std::vector<std::int32_t> indices;
  RigidTransform initial;
  FrameImage image;  // reused with its pyramid: one frame's memory for the whole series
  FramePyramid frame_pyramid;
  std::vector<std::uint8_t> dark_before(project.grains.size(), 0),
      moved_when_dark(project.grains.size(), 0);
  const std::size_t count = series.frames.size();
  for (std::size_t f = 0; f < count; ++f) {
    const auto frame_start = std::chrono::steady_clock::now();
    const FrameFile& file = series.frames[f];
    Progress p = progress.sub_range(0.08 + 0.9 * double(f) / double(count),
                                    0.08 + 0.9 * double(f + 1) / double(count));
    p.begin_step("frame " + std::to_string(file.index) + " (" + std::to_string(f + 1) + " of " +
                 std::to_string(count) + ")");
    p.check_cancelled();
    load_frame_image(file.path, options.voxel_size_mm, image);
    if (std::abs(image.spacing - voxel) > 1e-6 * voxel)
      throw FileError("'" + file.path.string() + "': voxels of " +
                      std::to_string(image.spacing * 1e3) + " mm; expected " +
                      std::to_string(voxel * 1e3) + " mm like the first frame");
    p.update(0.2);
    RegistrationResult registration =
        register_frame(pyramid, image, initial, options.registration, file.path.string(),
                       frame_pyramid, p.sub_range(0.2, 0.8));
    // A doubtful result from the previous frame's alignment is tried again from the scan's
    // own (no misalignment): starting from a frame misaligned the other way can leave the
    // optimiser in a local optimum (tiny at 5° and 5 voxels: 0.27, refused; 0.87 from no
    // misalignment).
    bool retried = false;
    if (registration.correlation < 0.5 && !(initial == RigidTransform{})) {
      const RegistrationResult again =
          register_frame(pyramid, image, RigidTransform{}, options.registration, file.path.string(),
                         frame_pyramid, p.sub_range(0.2, 0.8));
      retried = true;
      if (again.correlation > registration.correlation)
        registration = again;
    }
    // A frame that correlates this poorly with the grains at its best alignment is not a
    // frame of this sample at this voxel size; measuring it would only invent removals.
    if (!(registration.correlation >= 0.3))
      throw FileError(
          "'" + file.path.string() + "': correlation " + std::to_string(registration.correlation) +
          " with the project's grains after registration; expected at least 0.3 "
          "(is the voxel size right, " +
          std::to_string(image.spacing * 1e3) + " mm, and is it a frame of this sample?)");
    // The pyramid's optimum can sit 0.4–0.6 voxel off at a high correlation (twice the
    // iterations find the same optimum: it is the metric's); matching grains one by one
    // and fitting a rigid motion to the matches takes it the rest of the way. Grains known
    // to be gone before this frame are left out.
    std::vector<std::uint8_t> known(project.grains.size(), 0);
    for (std::size_t r = 0; r < known.size(); ++r)
      known[r] = dark_before[r] ? 0 : 1;
    // 64 grains fix a rigid motion to a few hundredths of a voxel; each match costs about
    // 10⁵ frame samples.
    constexpr std::size_t refinement_grains = 64;
    std::vector<GrainShift> shifts =
        local_shifts(model, FrameSampler(image, registration.frame_to_reference), project.grains,
                     known, refinement_grains);
    const double residual_before = rms_shift_voxels(shifts);
    double residual = residual_before;
    for (int round = 0; round < options.registration.refinement_rounds; ++round) {
      const RigidTransform refined =
          fit_to_local_shifts(image, registration.frame_to_reference, project.grains, shifts);
      std::vector<GrainShift> after = local_shifts(model, FrameSampler(image, refined),
                                                   project.grains, known, refinement_grains);
      const double refined_residual = rms_shift_voxels(after);
      if (!(refined_residual < residual))
        break;
      registration.frame_to_reference = refined;
      shifts = std::move(after);
      residual = refined_residual;
    }
    // Frames drift slowly: the next registration starts where this one ended, unless it
    // looks doubtful.
    initial = registration.correlation > 0.5 ? registration.frame_to_reference : RigidTransform{};
    const FrameSampler sampler(image, registration.frame_to_reference);
    std::vector<float> means = core_means(model, sampler);
    const GreyLevels levels = measure_grey_levels(model, sampler, means, file.path.string());
    TrackedFrame tracked;
    tracked.index = file.index;
    tracked.path = file.path;
    tracked.geometry.dims = image.dims;
    tracked.geometry.spacing = {image.spacing, image.spacing, image.spacing};
    tracked.geometry.origin = image.origin;
    tracked.geometry.type = image.type;
    tracked.geometry.source_path = fs::absolute(file.path).string();
    tracked.frame_to_reference = registration.frame_to_reference;
    tracked.correlation = registration.correlation;
    tracked.registration_retried = retried;
    tracked.residual_before_refinement_voxels = residual_before;
    tracked.levels = levels;
    std::vector<std::uint8_t> present(means.size(), 0);
    for (std::size_t r = 0; r < means.size(); ++r) {
      if (std::isnan(means[r])) {
        ++tracked.grains_not_imaged;
        continue;
      }
      means[r] = static_cast<float>(normalise_grey(means[r], levels, parameters.normalisation));
      present[r] = means[r] >= parameters.removal.grey_threshold ? 1 : 0;
    }
    // Grains whose core went dark for the first time: moved, or carried off?
    std::vector<std::size_t> candidates;
    for (std::size_t r = 0; r < means.size(); ++r)
      if (!std::isnan(means[r]) && !present[r] && !dark_before[r]) {
        candidates.push_back(r);
        dark_before[r] = 1;
      }
    const std::vector<std::uint8_t> moved = moved_grains(
        project.grains, project.avatars, model, sampler, levels, parameters.normalisation,
        parameters.removal.grey_threshold, candidates, present);
    for (std::size_t c = 0; c < candidates.size(); ++c)
      moved_when_dark[candidates[c]] = moved[c];
    p.update(0.9);
    tracked.residual_voxels = residual_misalignment_voxels(model, sampler, project.grains, present);
    normalised.push_back(std::move(means));
    indices.push_back(file.index);
    tracked.seconds = seconds_since(frame_start);
    p.message("frame " + std::to_string(file.index) + ": correlation " +
              std::to_string(tracked.correlation) + ", residual " +
              std::to_string(tracked.residual_voxels) + " voxels");
    result.frames.push_back(std::move(tracked));
  }

  progress.begin_step("deciding removals");
  result.excavation.removal_frame = removal_frames(indices, normalised, parameters.removal);
  result.excavation.moved.assign(project.grains.size(), 0);
  for (std::size_t r = 0; r < project.grains.size(); ++r)
    if (result.excavation.removal_frame[r] != Excavation::never_removed && moved_when_dark[r]) {
      result.excavation.moved[r] = 1;
      ++result.moved;
    }
  for (const FrameFile& file : series.frames) {
    result.excavation.frame_indices.push_back(file.index);
    result.excavation.frame_times_minutes.push_back(double(file.index) *
                                                    parameters.removal.frame_interval_minutes);
  }
  for (const std::int32_t r : result.excavation.removal_frame)
    if (r != Excavation::never_removed) {
      ++result.removed;
      for (TrackedFrame& t : result.frames)
        t.newly_removed += t.index == r ? 1 : 0;
    }
  result.seconds = seconds_since(start);
  progress.update(1.0);
  return result;
}

void apply_track_result(Project& project, TrackResult&& result, const Parameters& parameters) {
  std::erase_if(project.scans, [](const Scan& s) { return s.role == ScanRole::frame; });
  std::vector<std::string> inputs{"stage:segment"};
  for (std::size_t f = 0; f < result.frames.size(); ++f) {
    const TrackedFrame& t = result.frames[f];
    Scan scan;
    scan.name = t.path.stem().string();
    scan.role = ScanRole::frame;
    scan.frame_index = t.index;
    scan.time_minutes = result.excavation.frame_times_minutes[f];
    scan.volume = t.geometry;
    scan.to_reference = t.frame_to_reference;
    scan.registration_residual_voxels = t.residual_voxels;
    project.scans.push_back(std::move(scan));
    inputs.push_back(fs::absolute(t.path).string());
  }
  project.excavation = std::move(result.excavation);
  project.tunnels.clear();
  project.parameters = parameters;
  project.set_provenance(make_provenance("track", parameters, std::move(inputs)));
}

}  // namespace burrow::track
