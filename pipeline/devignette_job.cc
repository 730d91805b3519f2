#include "pipeline/devignette_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/colmap_model.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/kalibr.h"
#include "io/stopwatch.h"
#include "io/text_lines.h"

namespace flue::pipeline {
namespace {

namespace fs = std::filesystem;

// Observations of map points (colours BGR, 8-bit scale) and the camera of each.
struct Samples {
  std::vector<recon::ColourObservation> obs;
  std::vector<int> camera;  // index into flight.cameras
};

io::ColmapModel ReadModel(const std::string& dir) {
  if (!fs::is_regular_file(fs::path(dir) / "cameras.txt"))
    throw InputError(dir +
                     ": not a COLMAP text model (no cameras.txt); give `flue fast`'s sparse/ "
                     "folder or a model COLMAP exported as text");
  return io::ReadColmapText(dir);
}

// Every map point projected into every image of the model where it lands
// inside (the issue's "map points projected into the keyframes where they are
// visible"), not only where it was tracked: tracks join nearby keyframes, so
// a point's tracked views sit close together in the image and say little about
// the vignetting; the projections reach the neighbouring turns of the spiral.
// An observation's colour is the mean of a patch, wide enough that the
// registration error of a projection (a few px) hardly changes it.
Samples SampleObservations(const io::Dataset& flight, const io::ColmapModel& model,
                           const DevignetteOptions& o, DevignetteSummary& summary) {
  std::unordered_map<std::string, std::pair<int, std::size_t>> frame_of;
  for (std::size_t c = 0; c < flight.cameras.size(); ++c) {
    const io::CameraStream& stream = flight.cameras[c];
    for (std::size_t f = 0; f < stream.frames.size(); ++f)
      frame_of.emplace(stream.RelativePath(f), std::pair{static_cast<int>(c), f});
  }
  // The points, thinned evenly to at most max_points.
  std::vector<std::size_t> points;
  const std::size_t stride =
      std::max<std::size_t>(1, (model.points.size() + o.max_points - 1) / o.max_points);
  for (std::size_t p = 0; p < model.points.size(); p += stride) points.push_back(p);

  // The model's images that are frames of the flight, in the model's order.
  struct Source {
    std::size_t image = 0;
    int camera = 0;
    std::size_t frame = 0;
  };
  std::vector<Source> sources;
  std::string unmatched;
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    std::string name = model.images[i].name;
    if (name.rfind("./", 0) == 0) name.erase(0, 2);
    const auto it = frame_of.find(name);
    if (it == frame_of.end()) {
      ++summary.unmatched_images;
      if (unmatched.empty()) unmatched = model.images[i].name;
      continue;
    }
    sources.push_back({i, it->second.first, it->second.second});
  }
  const bool matched = !sources.empty();
  // One image's observations; images are decoded and sampled in parallel, a
  // few at a time (memory stays bounded), and merged in the model's order.
  struct ImageSamples {
    Samples samples;
    std::size_t dropped = 0;
    std::exception_ptr failed;
  };
  const auto sample = [&](const Source& source, ImageSamples& result) {
    const io::ColmapImage& image = model.images[source.image];
    const io::Camera& lens = model.cameras[static_cast<std::size_t>(image.camera)];
    const cv::Mat pixels =
        flight.cameras[static_cast<std::size_t>(source.camera)].frames.Load(source.frame);
    if (pixels.cols != lens.width() || pixels.rows != lens.height() || pixels.channels() != 3)
      throw InputError(image.name + ": the model's camera is " + std::to_string(lens.width()) +
                       "x" + std::to_string(lens.height()) + " px, the image " +
                       std::to_string(pixels.cols) + "x" + std::to_string(pixels.rows) +
                       " (colour expected)");
    const int patch =
        std::max(1, static_cast<int>(std::lround(o.patch_fraction * pixels.cols)) | 1);
    const int half = patch / 2;
    cv::Mat sums;  // box means in O(1); exact in 32 bits for 8-bit images up to 8 Mpx
    cv::integral(pixels, sums, pixels.total() < (1u << 23) ? CV_32S : CV_64F);
    const auto box = [&](int x, int y) -> cv::Vec3d {
      if (sums.depth() == CV_32S) {
        const auto* top = sums.ptr<cv::Vec3i>(y - half);
        const auto* bottom = sums.ptr<cv::Vec3i>(y + half + 1);
        return bottom[x + half + 1] - bottom[x - half] - top[x + half + 1] + top[x - half];
      }
      const auto* top = sums.ptr<cv::Vec3d>(y - half);
      const auto* bottom = sums.ptr<cv::Vec3d>(y + half + 1);
      return bottom[x + half + 1] - bottom[x - half] - top[x + half + 1] + top[x - half];
    };
    for (const std::size_t p : points) {
      const Eigen::Vector3d in_cam = image.cam_from_world * model.points[p].position;
      if (in_cam.z() < 0.05) continue;
      const auto pixel = lens.Project(in_cam);
      if (!pixel) continue;
      const int x = static_cast<int>(std::lround(pixel->x()));
      const int y = static_cast<int>(std::lround(pixel->y()));
      if (x < half || y < half || x >= pixels.cols - half || y >= pixels.rows - half) continue;
      const cv::Vec3d sum = box(x, y);
      const Eigen::Vector3d colour =
          Eigen::Vector3d(sum[0], sum[1], sum[2]) / static_cast<double>(patch * patch);
      if (colour.maxCoeff() >= o.saturated_level || colour.minCoeff() <= 0) {
        ++result.dropped;  // clipped: says nothing about the light
        continue;
      }
      result.samples.obs.push_back({static_cast<int>(p), *pixel, colour});
      result.samples.camera.push_back(source.camera);
    }
  };
  Samples out;
  const std::size_t chunk = 2 * static_cast<std::size_t>(std::max(1, cv::getNumThreads()));
  for (std::size_t begin = 0; begin < sources.size(); begin += chunk) {
    const std::size_t end = std::min(sources.size(), begin + chunk);
    std::vector<ImageSamples> results(end - begin);
    cv::parallel_for_(cv::Range(0, static_cast<int>(end - begin)), [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i) {
        const auto j = static_cast<std::size_t>(i);
        try {
          sample(sources[begin + j], results[j]);
        } catch (...) {
          results[j].failed = std::current_exception();
        }
      }
    });
    for (ImageSamples& r : results) {
      if (r.failed) std::rethrow_exception(r.failed);
      summary.dropped_observations += r.dropped;
      out.obs.insert(out.obs.end(), r.samples.obs.begin(), r.samples.obs.end());
      out.camera.insert(out.camera.end(), r.samples.camera.begin(), r.samples.camera.end());
    }
    ReportProgress(o.progress, {"observations", sources[end - 1].image + 1, model.images.size()});
  }
  if (!matched) {
    std::string message = "the model's images are not frames of ";
    message += flight.root;
    if (!unmatched.empty()) {
      message += " (e.g. ";
      message += unmatched;
      message += "; names must be paths below the flight root, as mav0/cam0/data/<t>.png)";
    }
    throw InputError(message);
  }
  return out;
}

// One round: each point's reference is the median of its observations as the
// current models correct them; each observation's scale is reference / colour.
std::vector<std::array<recon::VignettingModel, 3>> FitRound(
    const io::Dataset& flight, const Samples& samples,
    const std::vector<std::array<recon::VignettingModel, 3>>* current,
    const recon::VignettingFitOptions& fit, std::vector<CameraDevignetting>& report) {
  const std::size_t cameras = flight.cameras.size();
  std::vector<Eigen::Vector3d> corrected;
  if (current) {
    // Gains from the models' per-pixel maps (the spline itself costs 35
    // logarithms per evaluation, and this runs for every observation, channel and round).
    for (std::size_t i = 0; i < samples.obs.size(); ++i) {
      const recon::ColourObservation& ob = samples.obs[i];
      const auto& models = (*current)[static_cast<std::size_t>(samples.camera[i])];
      Eigen::Vector3d c;
      for (int ch = 0; ch < 3; ++ch) {
        const cv::Mat& map = models[static_cast<std::size_t>(ch)].GainMap();
        const int x = std::clamp(static_cast<int>(std::lround(ob.pixel.x())), 0, map.cols - 1);
        const int y = std::clamp(static_cast<int>(std::lround(ob.pixel.y())), 0, map.rows - 1);
        c[ch] = ob.colour[ch] * map.at<float>(y, x);
      }
      corrected.push_back(c);
    }
  }
  const std::vector<Eigen::Vector3d> scale =
      recon::ScalesAgainstMedians(samples.obs, current ? &corrected : nullptr);
  std::vector<std::array<std::vector<recon::VignettingObservation>, 3>> scales(cameras);
  for (std::size_t i = 0; i < samples.obs.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (std::isfinite(scale[i][c]))
        scales[static_cast<std::size_t>(samples.camera[i])][static_cast<std::size_t>(c)].push_back(
            {samples.obs[i].pixel, scale[i][c]});
  for (std::size_t k = 0; k < cameras; ++k) {
    if (scales[k][0].empty())
      throw InputError(flight.cameras[k].folder +
                       ": no map point is seen here and elsewhere; its vignetting cannot be "
                       "estimated (does the model cover this camera?)");
    report[k].observations = scales[k][0].size();
  }
  // The camera-channel fits are independent: in parallel.
  std::vector<std::optional<recon::VignettingModel>> fitted(3 * cameras);
  std::vector<std::exception_ptr> failed(3 * cameras);
  cv::parallel_for_(cv::Range(0, static_cast<int>(3 * cameras)), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const auto k = static_cast<std::size_t>(i / 3), c = static_cast<std::size_t>(i % 3);
      const io::Camera& camera = flight.cameras[k].calibration.camera;
      try {
        fitted[static_cast<std::size_t>(i)] = recon::FitVignetting(
            camera.width(), camera.height(), scales[k][c], fit, &report[k].fits[c]);
      } catch (...) {
        failed[static_cast<std::size_t>(i)] = std::current_exception();
      }
    }
  });
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
  std::vector<std::array<recon::VignettingModel, 3>> models;
  for (std::size_t k = 0; k < cameras; ++k)
    models.push_back({*fitted[3 * k], *fitted[3 * k + 1], *fitted[3 * k + 2]});
  return models;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The paper's measure: pairwise Manhattan distances of each point's colours,
// raw and corrected.
void ColourDistances(const Samples& samples, const std::vector<recon::ColourVignetting>& models,
                     std::vector<double>& before, std::vector<double>& after) {
  std::vector<recon::ColourObservation> corrected = samples.obs;
  for (std::size_t i = 0; i < corrected.size(); ++i)
    corrected[i].colour = corrected[i].colour.cwiseProduct(
        models[static_cast<std::size_t>(samples.camera[i])].Gain(corrected[i].pixel));
  before = recon::PairwiseColourDistances(samples.obs);
  after = recon::PairwiseColourDistances(corrected);
}

void WriteAttenuationPng(const std::string& path, const recon::ColourVignetting& v) {
  std::vector<cv::Mat> channels(3);
  for (int c = 0; c < 3; ++c) {
    cv::Mat a;
    cv::divide(1.0, v.channel(c).GainMap(), a);
    a.convertTo(channels[static_cast<std::size_t>(c)], CV_16UC1, 65535.0);
  }
  cv::Mat bgr;
  cv::merge(channels, bgr);
  if (!cv::imwrite(path, bgr)) throw IoError(path + ": cannot write");
}

// The flight again, images corrected (and cropped): the same data.csv, poses
// and camchain, intrinsics moved with the crop.
std::size_t WriteCorrectedFlight(const io::Dataset& flight,
                                 const std::vector<recon::ColourVignetting>& models,
                                 const std::string& dir, const DevignetteOptions& o) {
  std::vector<io::CameraCalibration> calibrations;
  std::size_t total = 0, written = 0;
  for (const io::CameraStream& s : flight.cameras) total += s.frames.size();
  for (std::size_t k = 0; k < flight.cameras.size(); ++k) {
    const io::CameraStream& stream = flight.cameras[k];
    io::CameraCalibration calibration = stream.calibration;
    const io::Camera& camera = calibration.camera;
    const cv::Rect crop = o.crop ? recon::CentreCrop(camera.width(), camera.height())
                                 : cv::Rect(0, 0, camera.width(), camera.height());
    io::PinholeIntrinsics k_new = camera.intrinsics();
    k_new.cx -= crop.x;
    k_new.cy -= crop.y;
    calibration.camera =
        io::Camera(crop.width, crop.height, k_new, camera.model(), camera.coeffs());
    const fs::path folder = fs::path(dir) / stream.folder;
    fs::create_directories(folder / "data");
    fs::copy_file(fs::path(flight.root) / stream.folder / "data.csv", folder / "data.csv",
                  fs::copy_options::overwrite_existing);
    io::WriteEurocSensorYaml((folder / "sensor.yaml").string(), calibration);
    calibrations.push_back(calibration);
    cv::Mat corrected;
    for (std::size_t f = 0; f < stream.frames.size(); ++f) {
      models[k].Apply(stream.frames.Load(f), corrected);
      const std::string path = (folder / "data" / stream.frames.frames()[f].file).string();
      if (!cv::imwrite(path, corrected(crop))) throw IoError(path + ": cannot write");
      ReportProgress(o.progress, {"correcting", ++written, total});
    }
  }
  io::WriteCamchain((fs::path(dir) / "camchain.yaml").string(), calibrations);
  if (!flight.poses_file.empty()) {
    const fs::path poses = fs::path(dir) / flight.poses_file;
    fs::create_directories(poses.parent_path());
    fs::copy_file(fs::path(flight.root) / flight.poses_file, poses,
                  fs::copy_options::overwrite_existing);
  }
  return written;
}

}  // namespace

std::string DevignetteOptions::Check() const {
  if (model_dir.empty()) return "a COLMAP text model of the flight is needed (--model)";
  if (!(patch_fraction > 0 && patch_fraction < 0.5))
    return "the colour patch (--patch) must be a fraction of the image width in (0, 0.5)";
  if (max_points < 1) return "at least one map point must be used (--points)";
  if (reference_rounds < 1) return "at least one fitting round is needed (--rounds)";
  if (saturated_level < 1 || saturated_level > 256) return "the saturation level must be 1-256";
  return fit.Check();
}

FlightVignetting EstimateVignetting(const io::Dataset& flight, const io::ColmapModel& model,
                                    const DevignetteOptions& options) {
  DevignetteOptions o = options;
  if (o.model_dir.empty()) o.model_dir = "(in memory)";
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (flight.cameras.empty()) throw InputError(flight.root + ": the flight has no cameras");
  FlightVignetting result;
  DevignetteSummary& summary = result.summary;
  auto start = std::chrono::steady_clock::now();
  const Samples samples = SampleObservations(flight, model, o, summary);
  summary.observations = samples.obs.size();
  std::unordered_set<int> points;
  for (const recon::ColourObservation& ob : samples.obs) points.insert(ob.point);
  summary.points = points.size();
  summary.seconds_observations = SecondsSince(start);

  start = std::chrono::steady_clock::now();
  summary.cameras.resize(flight.cameras.size());
  for (std::size_t k = 0; k < flight.cameras.size(); ++k)
    summary.cameras[k].name = flight.cameras[k].calibration.name;
  std::vector<std::array<recon::VignettingModel, 3>> models;
  // The references settle over the rounds: all but the last fit with a short
  // robust schedule, the last with the full one.
  recon::VignettingFitOptions quick = o.fit;
  quick.huber_iterations = std::min(quick.huber_iterations, 1);
  quick.tukey_iterations = std::min(quick.tukey_iterations, 1);
  for (int round = 0; round < o.reference_rounds; ++round) {
    const bool last = round + 1 == o.reference_rounds;
    models = FitRound(flight, samples, round == 0 ? nullptr : &models, last ? o.fit : quick,
                      summary.cameras);
    ReportProgress(o.progress, {"fitting", static_cast<std::size_t>(round + 1),
                                static_cast<std::size_t>(o.reference_rounds)});
  }
  for (std::size_t k = 0; k < models.size(); ++k) {
    result.cameras.emplace_back(models[k]);
    double lowest = 1;
    for (int c = 0; c < 3; ++c) {
      double max_gain = 0;
      cv::minMaxLoc(result.cameras[k].channel(c).GainMap(), nullptr, &max_gain);
      lowest = std::min(lowest, 1.0 / max_gain);
    }
    summary.cameras[k].min_attenuation = lowest;
  }
  summary.seconds_fit = SecondsSince(start);

  std::vector<double> before, after;
  ColourDistances(samples, result.cameras, before, after);
  summary.median_distance_before = Median(before);
  summary.median_distance_after = Median(after);
  summary.model_dir = o.model_dir;
  summary.reference_rounds = o.reference_rounds;
  summary.distance_pairs = before.size();
  result.distances_before = std::move(before);
  result.distances_after = std::move(after);
  return result;
}

void WriteVignettingFiles(const std::string& out_dir, const FlightVignetting& result) {
  const DevignetteSummary& summary = result.summary;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw IoError(out_dir + ": cannot create: " + ec.message());
  for (std::size_t k = 0; k < result.cameras.size(); ++k) {
    const std::string& name = summary.cameras[k].name;
    recon::WriteColourVignettingJson(out_dir + "/vignetting_" + name + ".json", result.cameras[k]);
    WriteAttenuationPng(out_dir + "/attenuation_" + name + ".png", result.cameras[k]);
  }
  recon::WriteDistanceHistogramPng(out_dir + "/colour_distances.png", result.distances_before,
                                   result.distances_after);
}

FlightVignetting Devignette(const io::Dataset& flight, const std::string& out_dir,
                            const DevignetteOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  FlightVignetting result = EstimateVignetting(flight, ReadModel(o.model_dir), o);
  DevignetteSummary& summary = result.summary;
  WriteVignettingFiles(out_dir, result);
  if (o.apply) {
    const auto start = std::chrono::steady_clock::now();
    summary.corrected_images = WriteCorrectedFlight(flight, result.cameras, out_dir + "/flight", o);
    summary.seconds_apply = SecondsSince(start);
  }

  summary.applied = o.apply;
  summary.cropped = o.crop;
  io::WriteJsonFile(out_dir + "/summary.json", ToJson(summary));
  return result;
}

nlohmann::json ToJson(const DevignetteSummary& summary) {
  nlohmann::json j;
  j["model"] = summary.model_dir;
  j["points"] = summary.points;
  j["observations"] = {{"used", summary.observations},
                       {"dropped_outside_or_saturated", summary.dropped_observations},
                       {"images_not_in_flight", summary.unmatched_images}};
  j["reference_rounds"] = summary.reference_rounds;
  for (std::size_t k = 0; k < summary.cameras.size(); ++k) {
    const CameraDevignetting& c = summary.cameras[k];
    nlohmann::json cam = {
        {"name", c.name}, {"observations", c.observations}, {"min_attenuation", c.min_attenuation}};
    const char* names[3] = {"blue", "green", "red"};
    for (int ch = 0; ch < 3; ++ch) {
      const recon::VignettingFitSummary& f = c.fits[static_cast<std::size_t>(ch)];
      cam["fit"][names[ch]] = {{"cg_iterations", f.cg_iterations},
                               {"robust_sigma", f.robust_sigma},
                               {"downweighted_fraction", f.downweighted},
                               {"extrapolated_cells", f.extrapolated}};
    }
    j["cameras"].push_back(cam);
  }
  j["colour_distance"] = {
      {"measure",
       "Manhattan distance between the 8-bit colours of every pair of observations "
       "of a point (Nieuwenhuisen et al., Fig. 21)"},
      {"pairs", summary.distance_pairs},
      {"median_before", summary.median_distance_before},
      {"median_after", summary.median_distance_after},
      {"reduction", summary.median_distance_before > 0
                        ? 1 - summary.median_distance_after / summary.median_distance_before
                        : 0.0}};
  j["seconds"] = {{"observations", summary.seconds_observations},
                  {"fit", summary.seconds_fit},
                  {"apply", summary.seconds_apply}};
  if (summary.applied) {
    j["corrected_flight"] = {
        {"folder", "flight"}, {"images", summary.corrected_images}, {"cropped", summary.cropped}};
  }
  return j;
}

}  // namespace flue::pipeline
