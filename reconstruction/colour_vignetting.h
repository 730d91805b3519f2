#pragma once

// Vignetting per colour channel from coloured observations of map points, and
// the paper's measure of it (Fig. 21): the pairwise Manhattan colour distances
// between observations of the same point, before and after correction.

#include <array>
#include <string>
#include <vector>

#include "reconstruction/vignetting.h"

namespace flue::recon {

struct ColourObservation {
  int point = 0;  // map point id
  Eigen::Vector2d pixel{0, 0};
  Eigen::Vector3d colour{0, 0, 0};  // 8-bit channel values, in the image's channel order
};

// Each observation's scale per channel against its point's reference, the
// median of the point's colours (eq. 4-5): I_r / I(u). With `reference` (one
// colour per observation, e.g. the colours as a correction makes them), the
// medians are taken of those instead. NaN for a point seen once or a dark value.
std::vector<Eigen::Vector3d> ScalesAgainstMedians(
    const std::vector<ColourObservation>& obs,
    const std::vector<Eigen::Vector3d>* reference = nullptr);
// Per channel: the finite scales of ScalesAgainstMedians with their pixels.
std::array<std::vector<VignettingObservation>, 3> ScalesFromColours(
    const std::vector<ColourObservation>& obs);

class ColourVignetting {
 public:
  explicit ColourVignetting(std::array<VignettingModel, 3> channels);
  const VignettingModel& channel(int c) const { return channels_[static_cast<std::size_t>(c)]; }
  // 3-channel 8-bit images: each channel times its own gain, saturated.
  void Apply(const cv::Mat& in, cv::Mat& out) const;
  Eigen::Vector3d Gain(const Eigen::Vector2d& pixel) const;

 private:
  std::array<VignettingModel, 3> channels_;
  cv::Mat gain_q8_;  // CV_16UC3, 8.8 fixed point
};

// One file per camera: {"channels": {"blue": model, "green": ..., "red": ...}},
// each model as WriteVignettingJson writes it. flue::IoError, flue::InputError.
void WriteColourVignettingJson(const std::string& path, const ColourVignetting& vignetting);
ColourVignetting ReadColourVignettingJson(const std::string& path);

ColourVignetting FitColourVignetting(int width, int height,
                                     const std::vector<ColourObservation>& obs,
                                     const VignettingFitOptions& options,
                                     std::array<VignettingFitSummary, 3>* summaries = nullptr);

// Manhattan distances between all pairs of observations of each point, of the
// corrected colours when `correction` is given.
std::vector<double> PairwiseColourDistances(const std::vector<ColourObservation>& obs,
                                            const ColourVignetting* correction = nullptr);

// Both histograms in one PNG (before grey, after blue), with the medians marked.
void WriteDistanceHistogramPng(const std::string& path, const std::vector<double>& before,
                               const std::vector<double>& after);

}  // namespace flue::recon
