#include "pipeline/suggest_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <numeric>
#include <thread>

#include <opencv2/core.hpp>

#include "io/error.h"
#include "io/tiled_tiff_reader.h"
#include "io/wall_file.h"

namespace flue::pipeline {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Rows [y0, y1) and columns [x0, x1) of level 0, columns taken round the seam
// when the wall wraps, NaN outside the wall otherwise.
cv::Mat ReadBlock(io::TiledTiffReader& reader, int x0, int x1, int y0, int y1, bool wraps) {
  const cv::Size size = reader.LevelSize(0);
  cv::Mat out(y1 - y0, x1 - x0, CV_32FC1, cv::Scalar(kNaN));
  int x = x0;
  while (x < x1) {
    int source = x;
    if (wraps) source = ((x % size.width) + size.width) % size.width;
    const int run = wraps ? std::min(x1 - x, size.width - source)
                          : (x < 0 ? std::min(x1, 0) - x : x1 - x);
    if (source >= 0 && source < size.width) {
      const int n = std::min(run, size.width - source);
      reader.ReadRegion(0, cv::Rect(source, y0, n, y1 - y0))
          .copyTo(out(cv::Rect(x - x0, 0, n, y1 - y0)));
      x += n;
    } else {
      x += std::max(1, run);
    }
  }
  return out;
}

struct Block {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // the core, level-0 pixels
  int rx0 = 0, rx1 = 0, ry0 = 0, ry1 = 0;  // what is read
};

// Candidates of two blocks that are one defect: the same kind and boxes that
// overlap (cracks: within the link distance).
bool Same(const recon::DefectCandidate& a, const recon::DefectCandidate& b, int link_px) {
  if (a.polyline != b.polyline) return false;
  const int m = a.polyline ? link_px : 0;
  const cv::Rect ga(a.box.x - m, a.box.y - m, a.box.width + 2 * m, a.box.height + 2 * m);
  return (ga & b.box).area() > 0;
}

recon::DefectCandidate Merge(recon::DefectCandidate a, const recon::DefectCandidate& b,
                             double px_m) {
  if (!a.polyline) return a.area_m2 >= b.area_m2 ? a : b;  // the block that saw all of it
  std::vector<Eigen::Vector2d> points = a.shape;
  points.insert(points.end(), b.shape.begin(), b.shape.end());
  // Re-ordered along the principal axis of both lines.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::Vector2d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors().col(1);
  std::sort(points.begin(), points.end(), [&](const auto& p, const auto& q) {
    return (p - mean).dot(axis) < (q - mean).dot(axis);
  });
  const double la = a.length_m, lb = b.length_m;
  a.shape = std::move(points);
  a.box |= b.box;
  const double along = std::abs((a.shape.back() - a.shape.front()).dot(axis));
  a.length_m = std::max({la, lb, along * px_m});
  a.depth_mm = (a.depth_mm * la + b.depth_mm * lb) / (la + lb);
  a.sigmas = std::max(a.sigmas, b.sigmas);
  a.score = std::max(a.score, b.score);
  return a;
}

}  // namespace

std::string SuggestOptions::Check() const {
  if (block_px < 256) return "blocks must be at least 256 px";
  if (!(margin_m >= 0)) return "the margin must not be negative";
  if (threads < 0) return "threads must not be negative";
  recon::DefectSuggestOptions d = detect;
  if (!(d.mm_per_px > 0)) d.mm_per_px = 1;  // set from the wall
  return d.Check();
}

std::vector<WallCandidate> SuggestDefects(const std::string& wall_dir, const SuggestOptions& options,
                                          SuggestSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string e = options.Check(); !e.empty())
    throw InputError("defects suggest: " + e);
  const io::WallImageGrid grid = io::ReadWallFile(wall_dir);
  const std::string layer = grid.folder + "/deviation_mm.tif";
  if (!std::filesystem::exists(layer))
    throw InputError(layer + ": no deviation layer (made by flue unwrap) beside " +
                     grid.folder + "/wall.json");
  io::TiledTiffReader probe(layer);
  if (probe.type() != CV_32FC1)
    throw InputError(layer + ": not a float deviation layer in millimetres");
  SuggestSummary s;
  s.width_px = probe.LevelSize(0).width;
  s.height_px = probe.LevelSize(0).height;
  s.mm_per_px = grid.mm_per_px;
  const double circumference_m = 2 * M_PI * grid.axis.radius_m;
  s.wraps = s.width_px * grid.MetresPerPx() >= 0.999 * circumference_m &&
            s.width_px * grid.MetresPerPx() <= 1.001 * circumference_m + grid.MetresPerPx();
  recon::DefectSuggestOptions detect = options.detect;
  detect.mm_per_px = grid.mm_per_px;
  // Blocks at least 3 m tall: the columns' level of an opening's height (step 1).
  const int block_px = std::max(options.block_px, static_cast<int>(std::ceil(3.0 / grid.MetresPerPx())));
  const int margin = static_cast<int>(std::ceil(options.margin_m / grid.MetresPerPx()));
  const int margin_x = std::max(margin, static_cast<int>(std::ceil(detect.row_window_m / grid.MetresPerPx())));

  std::vector<Block> blocks;
  for (int y = 0; y < s.height_px; y += block_px)
    for (int x = 0; x < s.width_px; x += block_px) {
      Block b{x, std::min(x + block_px, s.width_px), y, std::min(y + block_px, s.height_px)};
      b.ry0 = std::max(0, b.y0 - margin);
      b.ry1 = std::min(s.height_px, b.y1 + margin);
      b.rx0 = s.wraps ? b.x0 - margin_x : std::max(0, b.x0 - margin_x);
      b.rx1 = s.wraps ? b.x1 + margin_x : std::min(s.width_px, b.x1 + margin_x);
      blocks.push_back(b);
    }
  s.blocks = blocks.size();
  const int threads = options.threads > 0
                          ? options.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<recon::DefectCandidate> found;
  std::vector<double> sigmas;
  const int link_px = static_cast<int>(std::ceil(detect.crack_link_m / grid.MetresPerPx()));
  // One reader per worker (libtiff handles are not shared between threads).
  std::vector<std::unique_ptr<io::TiledTiffReader>> readers;
  for (int t = 0; t < threads; ++t) readers.push_back(std::make_unique<io::TiledTiffReader>(layer));
  for (std::size_t first = 0; first < blocks.size(); first += static_cast<std::size_t>(threads)) {
    ReportProgress(options.progress, {"blocks", first, blocks.size()});
    std::vector<std::future<std::pair<std::vector<recon::DefectCandidate>, recon::DefectBlockSummary>>> work;
    for (int t = 0; t < threads && first + static_cast<std::size_t>(t) < blocks.size(); ++t) {
      const Block b = blocks[first + static_cast<std::size_t>(t)];
      io::TiledTiffReader* reader = readers[static_cast<std::size_t>(t)].get();
      work.push_back(std::async(std::launch::async, [b, reader, &detect, &s] {
        const cv::Mat block = ReadBlock(*reader, b.rx0, b.rx1, b.ry0, b.ry1, s.wraps);
        recon::DefectBlockSummary bs;
        std::vector<recon::DefectCandidate> c = recon::SuggestDefectsInBlock(block, detect, &bs);
        std::vector<recon::DefectCandidate> kept;
        for (recon::DefectCandidate& d : c) {
          // Into wall pixels; kept when it touches the block's core (the
          // neighbours see the rest and the merge joins them).
          const cv::Point shift(b.rx0, b.ry0);
          d.box += shift;
          for (auto& p : d.shape) p += Eigen::Vector2d(shift.x, shift.y);
          const cv::Rect core(b.x0, b.y0, b.x1 - b.x0, b.y1 - b.y0);
          if ((d.box & core).area() == 0) continue;
          kept.push_back(std::move(d));
        }
        return std::make_pair(std::move(kept), bs);
      }));
    }
    for (auto& w : work) {
      auto [c, bs] = w.get();
      s.masked_installation_px += bs.masked_installation_px;
      s.masked_opening_px += bs.masked_opening_px;
      sigmas.push_back(bs.residual_sigma_mm);
      for (auto& d : c) found.push_back(std::move(d));
    }
  }
  ReportProgress(options.progress, {"blocks", blocks.size(), blocks.size()});
  if (!sigmas.empty()) {
    std::nth_element(sigmas.begin(), sigmas.begin() + static_cast<long>(sigmas.size() / 2), sigmas.end());
    s.residual_sigma_mm = sigmas[sigmas.size() / 2];
  }
  // Merge what the blocks' margins saw twice (repeated until nothing joins).
  for (bool joined = true; joined;) {
    joined = false;
    for (std::size_t i = 0; i < found.size() && !joined; ++i)
      for (std::size_t j = i + 1; j < found.size(); ++j)
        if (Same(found[i], found[j], link_px)) {
          found[i] = Merge(found[i], found[j], grid.MetresPerPx());
          found.erase(found.begin() + static_cast<long>(j));
          joined = true;
          break;
        }
  }
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.score > b.score; });
  std::vector<WallCandidate> out;
  for (recon::DefectCandidate& d : found) {
    WallCandidate w;
    for (const Eigen::Vector2d& p : d.shape) w.shape_uv.push_back(grid.UvAt(p));
    const Eigen::Vector2d a = grid.UvAt(Eigen::Vector2d(d.box.x, d.box.br().y));
    const Eigen::Vector2d b = grid.UvAt(Eigen::Vector2d(d.box.br().x, d.box.y));
    w.u_min = a.x();
    w.v_min = a.y();
    w.u_max = b.x();
    w.v_max = b.y();
    w.found = std::move(d);
    out.push_back(std::move(w));
  }
  s.candidates = out.size();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary) *summary = s;
  return out;
}

SuggestIntoProjectSummary SuggestIntoProject(io::ProjectDatabase* db, const std::string& wall_dir,
                                             const SuggestOptions& options) {
  SuggestIntoProjectSummary s;
  const std::vector<WallCandidate> found = SuggestDefects(wall_dir, options, &s.scan);
  std::vector<io::SuggestionRecord> known = db->Suggestions("accepted");
  for (const io::SuggestionRecord& r : db->Suggestions("rejected")) known.push_back(r);
  for (const io::DefectRecord& d : db->Defects()) {
    io::SuggestionRecord r;
    r.u_min_m = d.u_m - d.width_m / 2;
    r.u_max_m = d.u_m + d.width_m / 2;
    r.v_min_m = d.v_m - d.height_m / 2;
    r.v_max_m = d.v_m + d.height_m / 2;
    known.push_back(r);
  }
  s.replaced = db->RemoveOpenSuggestions();
  for (const WallCandidate& w : found) {
    const bool seen = std::any_of(known.begin(), known.end(), [&](const io::SuggestionRecord& k) {
      return k.Overlaps(w.u_min, w.u_max, w.v_min, w.v_max, 0.01);
    });
    if (seen) {
      ++s.skipped_known;
      continue;
    }
    io::SuggestionRecord r;
    r.category = w.found.category;
    r.score = w.found.score;
    r.depth_mm = w.found.depth_mm;
    r.sigmas = w.found.sigmas;
    r.area_m2 = w.found.area_m2;
    r.length_m = w.found.length_m;
    r.polyline = w.found.polyline;
    for (const Eigen::Vector2d& p : w.shape_uv) r.shape_uv.push_back({p.x(), p.y()});
    r.u_min_m = w.u_min;
    r.u_max_m = w.u_max;
    r.v_min_m = w.v_min;
    r.v_max_m = w.v_max;
    db->AddSuggestion(r);
    ++s.stored;
  }
  return s;
}

}  // namespace flue::pipeline
