#include "reconstruction/vignetting.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "io/error.h"
#include "reconstruction/colour_vignetting.h"
#include "simulation/rig.h"

namespace flue::recon {
namespace {

struct Truth {
  int width = 1920, height = 1200;
  sim::Vignetting model = sim::SimulatedVignetting(sim::SimulatedRig({1920, 1200, 0.2, 10}))[0];
  double max_v = 0;
  Truth() {
    for (int v = 0; v < height; v += 4) {
      for (int u = 0; u < width; u += 4) max_v = std::max(max_v, model.At(u, v));
    }
  }
  double Normalised(double u, double v) const { return model.At(u, v) / max_v; }
};

// Map points seen 4-12 times each at random pixels through the true vignetting,
// with 2 % noise, 8-bit quantisation and a fraction of gross outliers (specular
// spots brighten, occlusions darken); the reference is each point's median, as
// in flue's pipeline, so every point's scales share an unknown factor.
std::vector<VignettingObservation> Observe(const Truth& t, int points, double outliers,
                                           std::uint32_t seed, double max_x = 1e9) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0, std::min<double>(t.width - 1, max_x)),
      uy(0, t.height - 1), albedo(50, 230), unit(0, 1);
  std::normal_distribution<double> noise(0, 0.02);
  std::vector<VignettingObservation> out;
  for (int p = 0; p < points; ++p) {
    const double brightness = albedo(rng);
    const int views = 4 + static_cast<int>(unit(rng) * 9);
    std::vector<std::pair<Eigen::Vector2d, double>> seen;
    for (int k = 0; k < views; ++k) {
      const Eigen::Vector2d px(ux(rng), uy(rng));
      double i = brightness * t.model.At(px.x(), px.y()) * (1 + noise(rng));
      if (unit(rng) < outliers)
        i *= unit(rng) < 0.5 ? 1.5 + 1.5 * unit(rng) : 0.2 + 0.4 * unit(rng);
      seen.emplace_back(px, std::clamp(std::round(i), 1.0, 255.0));
    }
    std::vector<double> values;
    for (const auto& s : seen) values.push_back(s.second);
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    const double reference = values[values.size() / 2];
    for (const auto& s : seen) out.push_back({s.first, reference / s.second});
  }
  return out;
}

TEST(Vignetting, RecoversTheAttenuationWithTwentyPercentOutliers) {
  const Truth t;
  VignettingFitSummary summary;
  const VignettingModel model =
      FitVignetting(t.width, t.height, Observe(t, 4000, 0.2, 1), {}, &summary);
  double sum2 = 0, worst_crop = 0, max_a = 0;
  int n = 0;
  for (int v = 0; v < t.height; v += 8) {
    for (int u = 0; u < t.width; u += 8) max_a = std::max(max_a, model.Attenuation(u, v));
  }
  // The paper's crop: 1920x1200 -> 1775x1100, centred.
  const double crop_x = (1920 - 1775) / 2.0, crop_y = (1200 - 1100) / 2.0;
  for (int v = 0; v < t.height; v += 8) {
    for (int u = 0; u < t.width; u += 8) {
      const double e = model.Attenuation(u, v) / max_a - t.Normalised(u, v);
      sum2 += e * e;
      ++n;
      if (u >= crop_x && u < 1920 - crop_x && v >= crop_y && v < 1200 - crop_y) {
        worst_crop = std::max(worst_crop, std::abs(e));
      }
    }
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf(
      "vignetting: %zu observations, RMS %.2f %%, max in crop %.2f %%, %.0f %% down-weighted, %d "
      "CG "
      "iterations, %.3f s\n",
      summary.observations, 100 * rms, 100 * worst_crop, 100 * summary.downweighted,
      summary.cg_iterations, summary.seconds);
  EXPECT_LE(rms, 0.02);
  EXPECT_LE(worst_crop, 0.05);
  EXPECT_TRUE(summary.extrapolated.empty());
}

TEST(Vignetting, SparseRegionsAreReportedAndTheFitStillReturns) {
  const Truth t;
  VignettingFitSummary summary;
  // Nothing observed right of x = 1400.
  const VignettingModel model =
      FitVignetting(t.width, t.height, Observe(t, 3000, 0.1, 2, 1400), {}, &summary);
  EXPECT_FALSE(summary.extrapolated.empty());
  EXPECT_NE(summary.extrapolated.front().find("observation(s)"), std::string::npos);
  EXPECT_GT(model.Attenuation(1900, 600), 0);
}

TEST(Vignetting, ModelRoundTripsThroughJson) {
  const Truth t;
  const VignettingModel model = FitVignetting(t.width, t.height, Observe(t, 1000, 0.0, 4), {});
  const std::string path =
      (std::filesystem::temp_directory_path() / "flue-vignetting-test.json").string();
  WriteVignettingJson(path, model);
  const VignettingModel back = ReadVignettingJson(path);
  std::filesystem::remove(path);
  for (const auto& [u, v] : {std::pair{0, 0}, std::pair{960, 600}, std::pair{1919, 1199}}) {
    EXPECT_NEAR(back.Attenuation(u, v), model.Attenuation(u, v), 1e-12);
  }
  // The side conditions hold for the stored coefficients.
  EXPECT_NEAR(model.spline().Coefficients().sum(), 0, 1e-9);
}

TEST(Vignetting, CentreCropIsThePapersAtFullSize) {
  EXPECT_EQ(CentreCrop(1920, 1200), cv::Rect(72, 50, 1775, 1100));
  EXPECT_EQ(CentreCrop(960, 600).width, 888);
}

TEST(Vignetting, TooFewObservationsIsAClearError) {
  try {
    FitVignetting(1920, 1200, {}, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("got 0"), std::string::npos);
  }
}

TEST(Vignetting, GainMapFlattensAVignettedFlatField) {
  const Truth t;
  const VignettingModel model = FitVignetting(t.width, t.height, Observe(t, 3000, 0.0, 3), {});
  cv::Mat flat(t.height, t.width, CV_8UC3), corrected;
  for (int v = 0; v < t.height; ++v) {
    for (int u = 0; u < t.width; ++u)
      flat.at<cv::Vec3b>(v, u) =
          cv::Vec3b::all(static_cast<uchar>(std::lround(200 * t.Normalised(u, v))));
  }
  model.Apply(flat, corrected);
  double lo = 255, hi = 0;
  for (int v = 60; v < t.height - 60; v += 10) {
    for (int u = 80; u < t.width - 80; u += 10) {
      lo = std::min<double>(lo, corrected.at<cv::Vec3b>(v, u)[0]);
      hi = std::max<double>(hi, corrected.at<cv::Vec3b>(v, u)[0]);
    }
  }
  EXPECT_LE(hi - lo, 0.05 * hi) << lo << " .. " << hi;
}

}  // namespace
}  // namespace flue::recon

namespace flue::recon {
namespace {

// Coloured map points through per-channel vignetting (each lens colour falls off
// differently), 20 % outliers: the paper's measure must drop by >= 40 %.
TEST(ColourVignetting, MedianPairwiseColourDistanceDropsByFortyPercent) {
  const int w = 1920, h = 1200;
  const auto rig = sim::SimulatedRig({w, h, 0.2, 10});
  const std::array<sim::Vignetting, 3> truth = {
      sim::VignettingFor(rig[0].camera, -0.36, 0.08, -0.02),
      sim::VignettingFor(rig[0].camera, -0.32, 0.07, -0.02),
      sim::VignettingFor(rig[0].camera, -0.28, 0.06, -0.02)};
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ux(0, w - 1), uy(0, h - 1), level(40, 220), unit(0, 1);
  std::normal_distribution<double> noise(0, 0.02);
  std::vector<ColourObservation> obs;
  for (int p = 0; p < 3000; ++p) {
    const Eigen::Vector3d albedo(level(rng), level(rng), level(rng));
    const int views = 4 + static_cast<int>(unit(rng) * 8);
    for (int k = 0; k < views; ++k) {
      const Eigen::Vector2d px(ux(rng), uy(rng));
      const double outlier = unit(rng) < 0.2 ? (unit(rng) < 0.5 ? 2.0 : 0.4) : 1.0;
      Eigen::Vector3d c;
      for (int ch = 0; ch < 3; ++ch) {
        c[ch] = std::clamp(
            std::round(albedo[ch] * truth[ch].At(px.x(), px.y()) * outlier * (1 + noise(rng))), 1.0,
            255.0);
      }
      obs.push_back({p, px, c});
    }
  }
  std::array<VignettingFitSummary, 3> summaries;
  const ColourVignetting model = FitColourVignetting(w, h, obs, {}, &summaries);
  auto median = [](std::vector<double> d) {
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2];
  };
  const std::vector<double> before = PairwiseColourDistances(obs);
  const std::vector<double> after = PairwiseColourDistances(obs, &model);
  const double reduction = 1 - median(after) / median(before);
  std::printf("colour distance: median %.1f before, %.1f after (-%.0f %%)\n", median(before),
              median(after), 100 * reduction);
  EXPECT_GE(reduction, 0.4);
  const std::string png =
      (std::filesystem::temp_directory_path() / "flue-colour-histogram.png").string();
  WriteDistanceHistogramPng(png, before, after);
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  std::filesystem::remove(png);
}

}  // namespace
}  // namespace flue::recon
