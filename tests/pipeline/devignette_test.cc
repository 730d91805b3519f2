// Devignetting a simulated flight from the fast reconstruction's map, against
// the simulator's known lens vignetting.

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/colmap_model.h"
#include "io/dataset.h"
#include "io/error.h"
#include "io/text_lines.h"
#include "pipeline/devignette_job.h"
#include "pipeline/fast_job.h"
#include "reconstruction/fast_map.h"
#include "simulation/renderer.h"
#include "tests/support/flight_fixture.h"

namespace flue::pipeline {
namespace {

using io::testing::SimulatedFlight;
using io::testing::SimulateMockup;
using io::testing::TempDir;

sim::Vignetting TrueVignetting(const std::string& flight_root, const std::string& camera) {
  const auto j = nlohmann::json::parse(
      io::ReadTextFile(flight_root + "/ground_truth/vignetting.json"))[camera];
  sim::Vignetting v;
  v.k1 = j["k1"];
  v.k2 = j["k2"];
  v.k3 = j["k3"];
  v.cx = j["cx"];
  v.cy = j["cy"];
  v.norm_px = j["norm_px"];
  return v;
}

struct AttenuationError {
  double rms = 0, max_in_crop = 0;
};

// Vignetting is observable only up to scale: the estimate is compared after
// the best common scale (mean ratio), as relative errors.
AttenuationError Compare(const recon::VignettingModel& estimate, const sim::Vignetting& truth) {
  const int w = estimate.GainMap().cols, h = estimate.GainMap().rows;
  const cv::Rect crop = recon::CentreCrop(w, h);
  double sum = 0;
  std::size_t n = 0;
  constexpr int kStep = 4;
  for (int v = 0; v < h; v += kStep)
    for (int u = 0; u < w; u += kStep, ++n) sum += estimate.Attenuation(u, v) / truth.At(u, v);
  const double scale = sum / static_cast<double>(n);
  AttenuationError e;
  for (int v = 0; v < h; v += kStep) {
    for (int u = 0; u < w; u += kStep) {
      const double relative = estimate.Attenuation(u, v) / (scale * truth.At(u, v)) - 1;
      e.rms += relative * relative;
      if (crop.contains(cv::Point(u, v)))
        e.max_in_crop = std::max(e.max_in_crop, std::abs(relative));
    }
  }
  e.rms = std::sqrt(e.rms / static_cast<double>(n));
  return e;
}

class DevignetteFlight : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    flight_ = new SimulatedFlight(SimulateMockup(*dir_ / "flight", 640, 400, 0, "", false));
    FastJobOptions fast;
    fast.truth = flight_->truth;
    RunFastJob(flight_->flight, *dir_ / "fast", fast);
  }
  static void TearDownTestSuite() {
    delete flight_;
    delete dir_;
  }
  static TempDir* dir_;
  static SimulatedFlight* flight_;
};
TempDir* DevignetteFlight::dir_ = nullptr;
SimulatedFlight* DevignetteFlight::flight_ = nullptr;

// The bounds: RMS <= 2 % over the image, max <= 5 % inside the paper's
// crop, median pairwise colour distance -40 %. The flight is lit uniformly so
// that the lens vignetting is all there is to find.
TEST_F(DevignetteFlight, RecoversTheLensVignettingFromTheFastMap) {
  DevignetteOptions o;
  o.model_dir = *dir_ / "fast/sparse";
  o.apply = true;
  o.crop = true;
  const FlightVignetting v = Devignette(flight_->flight, *dir_ / "out", o);
  ASSERT_EQ(v.cameras.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const std::string name = "cam" + std::to_string(k);
    const sim::Vignetting truth = TrueVignetting(flight_->root, name);
    for (int c = 0; c < 3; ++c) {
      const AttenuationError e = Compare(v.cameras[k].channel(c), truth);
      std::cout << name << " channel " << c << ": RMS " << 100 * e.rms << " %, max in crop "
                << 100 * e.max_in_crop << " %\n";
      EXPECT_LE(e.rms, 0.02) << name << " channel " << c;
      EXPECT_LE(e.max_in_crop, 0.05) << name << " channel " << c;
    }
  }
  const DevignetteSummary& s = v.summary;
  std::cout << s.observations << " observations of " << s.points << " points; median colour "
            << "distance " << s.median_distance_before << " -> " << s.median_distance_after
            << "; fit " << s.seconds_fit << " s for both cameras\n";
  EXPECT_LE(s.median_distance_after, 0.6 * s.median_distance_before);

  // The corrected flight: a flight again, cropped, the principal point moved along.
  io::DatasetOptions d;
  d.root = *dir_ / "out/flight";
  const io::Dataset corrected = io::LoadDataset(d);
  ASSERT_EQ(corrected.cameras.size(), 2u);
  const cv::Rect crop = recon::CentreCrop(640, 400);
  for (std::size_t k = 0; k < 2; ++k) {
    const io::Camera& before = flight_->flight.cameras[k].calibration.camera;
    const io::Camera& after = corrected.cameras[k].calibration.camera;
    EXPECT_EQ(after.width(), crop.width);
    EXPECT_EQ(after.height(), crop.height);
    EXPECT_DOUBLE_EQ(after.intrinsics().cx, before.intrinsics().cx - crop.x);
    EXPECT_DOUBLE_EQ(after.intrinsics().cy, before.intrinsics().cy - crop.y);
    EXPECT_EQ(corrected.cameras[k].frames.size(), flight_->flight.cameras[k].frames.size());
    const cv::Mat image = corrected.cameras[k].frames.Load(3);
    EXPECT_EQ(image.size(), crop.size());
  }
  EXPECT_EQ(corrected.trajectory.size(), flight_->flight.trajectory.size());
  EXPECT_EQ(s.corrected_images, 2 * flight_->flight.cameras[0].frames.size());
  // What the operator opens: the attenuation images and the histogram.
  EXPECT_EQ(cv::imread(*dir_ / "out/attenuation_cam0.png", cv::IMREAD_UNCHANGED).depth(), CV_16U);
  EXPECT_FALSE(cv::imread(*dir_ / "out/colour_distances.png").empty());
  const recon::ColourVignetting back =
      recon::ReadColourVignettingJson(*dir_ / "out/vignetting_cam1.json");
  EXPECT_NEAR(back.channel(1).Attenuation(10, 20), v.cameras[1].channel(1).Attenuation(10, 20),
              1e-9);
}

TEST_F(DevignetteFlight, AModelOfAnotherFlightIsRefusedByName) {
  TempDir other;
  io::ColmapModel model = io::ReadColmapText(*dir_ / "fast/sparse");
  for (io::ColmapImage& image : model.images) image.name = "elsewhere/" + image.name;
  io::WriteColmapText(other.path().string(), model);
  DevignetteOptions o;
  o.model_dir = other.path().string();
  try {
    Devignette(flight_->flight, other / "out", o);
    FAIL() << "a model of other images was used";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("e.g. elsewhere/mav0/cam0/data/"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(other / "out"));
}

TEST_F(DevignetteFlight, ACameraWithoutObservationsIsNamed) {
  TempDir other;
  io::ColmapModel model = io::ReadColmapText(*dir_ / "fast/sparse");
  std::erase_if(model.images, [](const io::ColmapImage& i) { return i.camera == 1; });
  for (io::ColmapPoint& p : model.points) p.track.clear();  // the tracks named cam1's images
  io::WriteColmapText(other.path().string(), model);
  DevignetteOptions o;
  o.model_dir = other.path().string();
  try {
    Devignette(flight_->flight, other / "out", o);
    FAIL() << "cam1 had no observations";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mav0/cam1: no map point"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flue::pipeline
