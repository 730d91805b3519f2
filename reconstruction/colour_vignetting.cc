#include "reconstruction/colour_vignetting.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/json_file.h"
#include "io/text_lines.h"

namespace flue::recon {

std::vector<Eigen::Vector3d> ScalesAgainstMedians(const std::vector<ColourObservation>& obs,
                                                  const std::vector<Eigen::Vector3d>* reference) {
  if (reference && reference->size() != obs.size())
    throw InputError("one reference colour per observation is needed");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> out(obs.size(), Eigen::Vector3d::Constant(nan));
  std::map<int, std::vector<std::size_t>> by_point;
  for (std::size_t i = 0; i < obs.size(); ++i) by_point[obs[i].point].push_back(i);
  std::vector<double> values;
  for (const auto& [point, views] : by_point) {
    if (views.size() < 2) continue;  // one view says nothing about vignetting
    for (int c = 0; c < 3; ++c) {
      values.clear();
      for (const std::size_t i : views)
        values.push_back(reference ? (*reference)[i][c] : obs[i].colour[c]);
      const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
      std::nth_element(values.begin(), mid, values.end());
      const double median = *mid;
      if (median <= 0) continue;
      for (const std::size_t i : views)
        if (obs[i].colour[c] > 0) out[i][c] = median / obs[i].colour[c];
    }
  }
  return out;
}

std::array<std::vector<VignettingObservation>, 3> ScalesFromColours(
    const std::vector<ColourObservation>& obs) {
  const std::vector<Eigen::Vector3d> scales = ScalesAgainstMedians(obs);
  std::array<std::vector<VignettingObservation>, 3> out;
  for (std::size_t i = 0; i < obs.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (std::isfinite(scales[i][c]))
        out[static_cast<std::size_t>(c)].push_back({obs[i].pixel, scales[i][c]});
  return out;
}

ColourVignetting::ColourVignetting(std::array<VignettingModel, 3> channels)
    : channels_(std::move(channels)) {
  std::vector<cv::Mat> q8(3);
  for (int c = 0; c < 3; ++c)
    channels_[static_cast<std::size_t>(c)].GainMap().convertTo(q8[c], CV_16UC1, 256.0);
  cv::merge(q8, gain_q8_);
}

Eigen::Vector3d ColourVignetting::Gain(const Eigen::Vector2d& pixel) const {
  Eigen::Vector3d g;
  for (int c = 0; c < 3; ++c)
    g[c] = 1.0 / channels_[static_cast<std::size_t>(c)].Attenuation(pixel.x(), pixel.y());
  return g;
}

void ColourVignetting::Apply(const cv::Mat& in, cv::Mat& out) const {
  if (in.type() != CV_8UC3 || in.size() != gain_q8_.size()) {
    throw InputError("colour devignetting expects 8-bit 3-channel images of " +
                     std::to_string(gain_q8_.cols) + "x" + std::to_string(gain_q8_.rows) + " px");
  }
  out.create(in.size(), in.type());
  cv::parallel_for_(cv::Range(0, in.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const std::uint8_t* src = in.ptr<std::uint8_t>(v);
      const std::uint16_t* g = gain_q8_.ptr<std::uint16_t>(v);
      std::uint8_t* dst = out.ptr<std::uint8_t>(v);
      for (int k = 0; k < in.cols * 3; ++k) {
        dst[k] = static_cast<std::uint8_t>(
            std::min<std::uint32_t>((src[k] * std::uint32_t{g[k]} + 128) >> 8, 255));
      }
    }
  });
}

namespace {
constexpr const char* kChannelNames[3] = {"blue", "green", "red"};
}  // namespace

void WriteColourVignettingJson(const std::string& path, const ColourVignetting& vignetting) {
  nlohmann::json j;
  j["channel_order"] = "BGR, as OpenCV stores the images";
  for (int c = 0; c < 3; ++c)
    j["channels"][kChannelNames[c]] =
        nlohmann::json::parse(VignettingJsonText(vignetting.channel(c)));
  io::WriteJsonFile(path, j);
}

ColourVignetting ReadColourVignettingJson(const std::string& path) {
  try {
    const nlohmann::json j = nlohmann::json::parse(io::ReadTextFile(path));
    const auto channel = [&](int c) {
      return VignettingFromJsonText(j.at("channels").at(kChannelNames[c]).dump(),
                                    path + " (" + kChannelNames[c] + ")");
    };
    return ColourVignetting({channel(0), channel(1), channel(2)});
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not a flue colour vignetting model: " + e.what());
  }
}

ColourVignetting FitColourVignetting(int width, int height,
                                     const std::vector<ColourObservation>& obs,
                                     const VignettingFitOptions& options,
                                     std::array<VignettingFitSummary, 3>* summaries) {
  const auto scales = ScalesFromColours(obs);
  std::array<VignettingFitSummary, 3> s;
  ColourVignetting model({FitVignetting(width, height, scales[0], options, &s[0]),
                          FitVignetting(width, height, scales[1], options, &s[1]),
                          FitVignetting(width, height, scales[2], options, &s[2])});
  if (summaries) *summaries = s;
  return model;
}

std::vector<double> PairwiseColourDistances(const std::vector<ColourObservation>& obs,
                                            const ColourVignetting* correction) {
  std::map<int, std::vector<Eigen::Vector3d>> by_point;
  for (const ColourObservation& o : obs) {
    Eigen::Vector3d colour = o.colour;
    if (correction) colour = colour.cwiseProduct(correction->Gain(o.pixel)).cwiseMin(255.0);
    by_point[o.point].push_back(colour);
  }
  std::vector<double> d;
  for (const auto& [point, colours] : by_point) {
    for (std::size_t i = 0; i < colours.size(); ++i) {
      for (std::size_t j = i + 1; j < colours.size(); ++j)
        d.push_back((colours[i] - colours[j]).cwiseAbs().sum());
    }
  }
  return d;
}

void WriteDistanceHistogramPng(const std::string& path, const std::vector<double>& before,
                               const std::vector<double>& after) {
  constexpr int kBins = 64, kWidth = 640, kHeight = 360, kMargin = 30;
  const double top =
      std::max(1.0, std::max(before.empty() ? 0.0 : *std::max_element(before.begin(), before.end()),
                             after.empty() ? 0.0 : *std::max_element(after.begin(), after.end())));
  auto histogram = [&](const std::vector<double>& d) {
    std::vector<double> h(kBins, 0);
    for (const double x : d) h[std::min(kBins - 1, static_cast<int>(x / top * kBins))] += 1;
    for (double& v : h) v /= std::max<std::size_t>(1, d.size());
    return h;
  };
  const std::vector<double> hb = histogram(before), ha = histogram(after);
  const double peak =
      std::max(*std::max_element(hb.begin(), hb.end()), *std::max_element(ha.begin(), ha.end()));
  cv::Mat plot(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const double bin_w = (kWidth - 2.0 * kMargin) / kBins;
  auto draw = [&](const std::vector<double>& h, const cv::Scalar& colour, int offset) {
    for (int b = 0; b < kBins; ++b) {
      const int x = kMargin + static_cast<int>(b * bin_w) + offset;
      const int y = kHeight - kMargin - static_cast<int>(h[b] / peak * (kHeight - 2 * kMargin));
      cv::rectangle(plot, cv::Point(x, y),
                    cv::Point(x + static_cast<int>(bin_w / 2), kHeight - kMargin), colour,
                    cv::FILLED);
    }
  };
  draw(hb, cv::Scalar(160, 160, 160), 0);
  draw(ha, cv::Scalar(200, 90, 20), static_cast<int>(bin_w / 2));
  cv::line(plot, cv::Point(kMargin, kHeight - kMargin),
           cv::Point(kWidth - kMargin, kHeight - kMargin), cv::Scalar(0, 0, 0));
  cv::putText(plot,
              "pairwise Manhattan colour distance, 0-" + std::to_string(static_cast<int>(top)),
              cv::Point(kMargin, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  cv::putText(plot, "grey: before, blue: after", cv::Point(kMargin, 40), cv::FONT_HERSHEY_SIMPLEX,
              0.5, cv::Scalar(0, 0, 0));
  if (!cv::imwrite(path, plot)) throw IoError(path + ": cannot write the histogram");
}

}  // namespace flue::recon
