#include "io/deep_zoom.h"

#include <cmath>
#include <filesystem>
#include <optional>
#include <regex>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/error.h"
#include "io/text_lines.h"

namespace flue::io {

std::string DeepZoomOptions::Check() const {
  if (tile_px < 16 || tile_px > 4096 || tile_px % 2 != 0)
    return "Deep Zoom tile size must be even, 16-4096";
  if (overlap < 0 || overlap > tile_px / 4)
    return "Deep Zoom overlap must be 0 to a quarter of a tile";
  if (format != "jpg" && format != "png") return "Deep Zoom format must be jpg or png";
  return {};
}

namespace {

namespace fs = std::filesystem;

struct LevelWriter {
  const DeepZoomOptions& o;
  fs::path files;
  std::vector<int> params;
  DeepZoomSummary* summary;

  fs::path Directory(int level) const {
    fs::path dir = files / std::to_string(level);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw IoError(dir.string() + ": cannot create: " + ec.message());
    return dir;
  }
  cv::Rect TileRect(int col, int row, const cv::Size& level) const {
    return DeepZoomTileRect(col, row, level, o.tile_px, o.overlap);
  }
  void Write(const fs::path& dir, int col, int row, const cv::Mat& tile) const {
    const std::string path =
        (dir / (std::to_string(col) + "_" + std::to_string(row) + "." + o.format)).string();
    if (!cv::imwrite(path, tile, params)) throw IoError(path + ": cannot write");
    ++summary->tiles;
  }
  // Levels `top` down to 0 from an image in memory.
  void WriteFrom(cv::Mat level, int top) const {
    for (int l = top; l >= 0; --l) {
      const fs::path dir = Directory(l);
      for (int row = 0; row * o.tile_px < level.rows; ++row)
        for (int col = 0; col * o.tile_px < level.cols; ++col)
          Write(dir, col, row, level(TileRect(col, row, level.size())));
      ++summary->levels;
      if (l > 0) {
        cv::Mat next;
        cv::resize(level, next, cv::Size((level.cols + 1) / 2, (level.rows + 1) / 2), 0, 0,
                   cv::INTER_AREA);
        level = next;
      }
    }
  }
};

}  // namespace

int DeepZoomMaxLevel(const cv::Size& size) {
  return static_cast<int>(std::ceil(std::log2(std::max(size.width, size.height))));
}

cv::Rect DeepZoomTileRect(int col, int row, const cv::Size& level_size, int tile_px, int overlap) {
  const int x0 = std::max(0, col * tile_px - overlap), y0 = std::max(0, row * tile_px - overlap);
  const int x1 = std::min(level_size.width, (col + 1) * tile_px + overlap);
  const int y1 = std::min(level_size.height, (row + 1) * tile_px + overlap);
  return {x0, y0, x1 - x0, y1 - y0};
}

DeepZoomSummary WriteDeepZoom(const std::string& base, const cv::Size& size, int type,
                              const RegionSource& source, const DeepZoomOptions& o) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (size.width <= 0 || size.height <= 0 || (type != CV_8UC1 && type != CV_8UC3))
    throw InputError("Deep Zoom takes a non-empty 8-bit grey or colour image");
  DeepZoomSummary summary;
  const LevelWriter writer{o, base + "_files",
                           o.format == "jpg"
                               ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality}
                               : std::vector<int>{},
                           &summary};
  const int max_level = DeepZoomMaxLevel(size);
  const fs::path dir = writer.Directory(max_level);
  // Even tile origins (tile_px is even or the level has one tile) let each tile
  // halve on its own into the next level.
  cv::Mat half(cv::Size((size.width + 1) / 2, (size.height + 1) / 2), type);
  const int cols = (size.width + o.tile_px - 1) / o.tile_px;
  const int rows = (size.height + o.tile_px - 1) / o.tile_px;
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < cols; ++col) {
      const cv::Rect rect = writer.TileRect(col, row, size);
      const cv::Mat tile = source(rect);
      if (tile.size() != rect.size() || tile.type() != type)
        throw Error("Deep Zoom source returned a region of the wrong size or type");
      writer.Write(dir, col, row, tile);
      const cv::Rect core =
          cv::Rect(col * o.tile_px, row * o.tile_px, o.tile_px, o.tile_px) & cv::Rect({}, size);
      const cv::Rect target(core.x / 2, core.y / 2, (core.width + 1) / 2, (core.height + 1) / 2);
      cv::Mat halved;
      cv::resize(tile(core - rect.tl()), halved, target.size(), 0, 0, cv::INTER_AREA);
      halved.copyTo(half(target & cv::Rect({}, half.size())));
    }
    ReportProgress(o.progress, {"deep zoom", static_cast<std::size_t>(row + 1) * cols,
                                static_cast<std::size_t>(rows) * cols});
  }
  ++summary.levels;
  if (max_level > 0) writer.WriteFrom(half, max_level - 1);
  std::ofstream out = OpenForWriting(base + ".dzi");
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<Image xmlns=\"http://schemas.microsoft.com/deepzoom/2008\" Format=\"" << o.format
      << "\" Overlap=\"" << o.overlap << "\" TileSize=\"" << o.tile_px << "\">\n"
      << "  <Size Width=\"" << size.width << "\" Height=\"" << size.height << "\"/>\n</Image>\n";
  CloseChecked(out, base + ".dzi");
  return summary;
}

DeepZoomSummary WriteDeepZoom(const std::string& base, const cv::Mat& image,
                              const DeepZoomOptions& o) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw InputError("Deep Zoom takes an 8-bit grey or colour image");
  return WriteDeepZoom(
      base, image.size(), image.type(), [&](const cv::Rect& r) { return image(r); }, o);
}

// --- reading -----------------------------------------------------------------

Eigen::Vector2i DeepZoomInfo::LevelSize(int level) const {
  Eigen::Vector2i s(width, height);
  for (int l = max_level; l > level; --l) s = (s.array() + 1) / 2;
  return s;
}

double DeepZoomInfo::LevelScale(int level) const { return std::ldexp(1.0, level - max_level); }

std::string DeepZoomInfo::TilePath(int level, int col, int row) const {
  return files_dir + "/" + std::to_string(level) + "/" + std::to_string(col) + "_" +
         std::to_string(row) + "." + format;
}

namespace {

// The value of attribute `name` in `element`'s start tag, either quote.
std::optional<std::string> Attribute(const std::string& xml, const std::string& element,
                                     const std::string& name) {
  const std::regex tag("<\\s*(?:\\w+:)?" + element + "\\b([^>]*)>");
  std::smatch m;
  if (!std::regex_search(xml, m, tag)) return std::nullopt;
  const std::string attributes = m[1].str();
  const std::regex attribute("\\b" + name + "\\s*=\\s*(?:\"([^\"]*)\"|'([^']*)')");
  if (!std::regex_search(attributes, m, attribute)) return std::nullopt;
  return m[1].matched ? m[1].str() : m[2].str();
}

}  // namespace

DeepZoomInfo ReadDeepZoomInfo(const std::string& dzi_path) {
  if (!fs::exists(dzi_path)) throw InputError(dzi_path + ": no such Deep Zoom image");
  const std::string xml = ReadTextFile(dzi_path);
  DeepZoomInfo d;
  const auto number = [&](const char* element, const char* name) {
    const std::optional<std::string> text = Attribute(xml, element, name);
    const std::optional<std::int64_t> v = text ? ParseInt64(*text) : std::nullopt;
    if (!v || *v < 0 || *v > (1 << 30))
      throw InputError(dzi_path + ": not a Deep Zoom image (no valid " + element + " " + name +
                       ")");
    return static_cast<int>(*v);
  };
  d.tile_px = number("Image", "TileSize");
  d.overlap = number("Image", "Overlap");
  d.width = number("Size", "Width");
  d.height = number("Size", "Height");
  const std::optional<std::string> format = Attribute(xml, "Image", "Format");
  if (!format || format->empty() || d.tile_px == 0 || d.width == 0 || d.height == 0)
    throw InputError(dzi_path + ": not a Deep Zoom image (Format, TileSize or Size missing)");
  d.format = *format;
  d.max_level = DeepZoomMaxLevel({d.width, d.height});
  const fs::path p(dzi_path);
  d.files_dir = (p.parent_path() / (p.stem().string() + "_files")).string();
  return d;
}

}  // namespace flue::io
