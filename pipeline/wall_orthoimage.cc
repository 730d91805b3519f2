#include "pipeline/wall_orthoimage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <utility>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/deep_zoom.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/stopwatch.h"
#include "io/wall_file.h"
#include "pipeline/wall_rows.h"
#include "reconstruction/deviation.h"
#include "reconstruction/unwrap.h"
#include "reconstruction/wall_surface_fit.h"
#include "render/gl_tile_renderer.h"
#include "render/wall_tiles.h"
#include "vtk/vtk_mesh.h"

namespace flue::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

// The rendered wall, tile by tile as the writers ask for regions. Writers go
// through the image row-major, so rows of tiles above the requested region are
// dropped: at most about two rows of tiles, and their triangles, are held.
class RenderedWall {
 public:
  RenderedWall(const WallRowFiles& rows, const render::WallImage& image,
               const render::TileGrid& grid, render::GlTileRenderer& renderer)
      : rows_(rows), image_(image), grid_(grid), renderer_(renderer) {}

  // Starts a new pass over the image.
  void Restart() {
    cache_.clear();
    loaded_.clear();
  }
  cv::Mat Colour(const cv::Rect& region) { return Assemble(region, false); }
  cv::Mat Value(const cv::Rect& region) { return Assemble(region, true); }
  std::size_t rendered() const { return rendered_; }

 private:
  struct Row {
    render::WallMesh mesh;
    render::TileBins bins;
  };

  cv::Mat Assemble(const cv::Rect& region, bool value) {
    cv::Mat out(region.size(), value ? CV_32FC1 : CV_8UC3);
    const int r0 = region.y / grid_.tile_height_px, r1 = (region.br().y - 1) / grid_.tile_height_px;
    const int c0 = region.x / grid_.tile_width_px, c1 = (region.br().x - 1) / grid_.tile_width_px;
    for (auto it = cache_.begin(); it != cache_.end();)
      it = it->first.first < r0 ? cache_.erase(it) : std::next(it);
    for (auto it = loaded_.begin(); it != loaded_.end();)
      it = it->first < r0 ? loaded_.erase(it) : std::next(it);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        const cv::Rect rect = grid_.TileRect(c, r);
        const cv::Rect overlap = rect & region;
        const render::TileLayers& tile = Tile(c, r, rect);
        (value ? tile.value : tile.colour)(overlap - rect.tl()).copyTo(out(overlap - region.tl()));
      }
    return out;
  }
  const render::TileLayers& Tile(int c, int r, const cv::Rect& rect) {
    const auto key = std::make_pair(r, c);
    auto it = cache_.find(key);
    if (it == cache_.end()) {
      auto row = loaded_.find(r);
      if (row == loaded_.end()) {
        render::WallMesh mesh = rows_.Row(r);
        render::TileBins bins(mesh, image_, grid_);
        row = loaded_.emplace(r, Row{std::move(mesh), std::move(bins)}).first;
      }
      const std::vector<render::TileVertex> vertices =
          render::TileVertices(row->second.mesh, row->second.bins.Faces(c, r), image_, rect);
      it = cache_.emplace(key, renderer_.Render(vertices, rect.size())).first;
      ++rendered_;
    }
    return it->second;
  }

  const WallRowFiles& rows_;
  const render::WallImage& image_;
  render::TileGrid grid_;
  render::GlTileRenderer& renderer_;
  std::map<int, Row> loaded_;
  std::map<std::pair<int, int>, render::TileLayers> cache_;
  std::size_t rendered_ = 0;
};

// Per input vertex, what the face pass needs once the deviation is known.
struct UnwrappedVertex {
  double theta = 0, v_m = 0;
  float radial_m = 0, value = 0;
  std::uint8_t rgb[3] = {128, 128, 128};
};

[[noreturn]] void NotFinite(const io::MeshBlocks& mesh, std::size_t vertex,
                            const Eigen::Vector3f& p) {
  throw InputError(mesh.name() + ": vertex " + std::to_string(vertex) + " is not finite (" +
                   std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
                   std::to_string(p.z()) + "); remove it or fix the mesh");
}

// Every `stride`-th vertex, as FitChimneyAxis would subsample them.
std::vector<Eigen::Vector3d> AxisFitPoints(const io::MeshBlocks& mesh, std::size_t max_points) {
  const std::size_t n = mesh.counts().vertices;
  const std::size_t stride = std::max<std::size_t>(1, n / max_points + (n % max_points != 0));
  std::vector<Eigen::Vector3d> points;
  points.reserve(n / stride + 1);
  mesh.ForEachVertexBlock([&](std::size_t first, const std::vector<Eigen::Vector3f>& vertices,
                              const std::vector<io::MeshBlocks::Rgb>&) {
    for (std::size_t k = 0; k < vertices.size(); ++k) {
      if (!vertices[k].allFinite()) NotFinite(mesh, first + k, vertices[k]);
      if ((first + k) % stride == 0) points.push_back(vertices[k].cast<double>());
    }
  });
  return points;
}

// Unwraps every vertex (theta, height, radial offset, colour); `samples` get
// the wall samples for the deviation layer.
std::vector<UnwrappedVertex> UnwrapVertices(const io::MeshBlocks& mesh, const io::ChimneyAxis& axis,
                                            std::vector<recon::WallSample>* samples) {
  const Eigen::Isometry3d chimney_from_world = axis.ChimneyFromWorld();
  std::vector<UnwrappedVertex> out(mesh.counts().vertices);
  samples->resize(out.size());
  mesh.ForEachVertexBlock([&](std::size_t first, const std::vector<Eigen::Vector3f>& vertices,
                              const std::vector<io::MeshBlocks::Rgb>& colours) {
    for (std::size_t k = 0; k < vertices.size(); ++k) {
      if (!vertices[k].allFinite()) NotFinite(mesh, first + k, vertices[k]);
      const recon::WallPoint w =
          recon::UnwrapPoint(chimney_from_world, axis, vertices[k].cast<double>());
      UnwrappedVertex& u = out[first + k];
      u.theta = w.theta;
      u.v_m = w.v_m;
      u.radial_m = static_cast<float>(w.radial_m);
      if (!colours.empty())
        for (int c = 0; c < 3; ++c) u.rgb[c] = colours[k][c];
      (*samples)[first + k] = {w.theta, w.v_m, w.radial_m};
    }
  });
  return out;
}

// The face pass: each face unwrapped (twice across the seam, recon::SeamCopies)
// and sorted into the row files. Returns the faces that crossed the seam.
std::size_t SortFaces(const io::MeshBlocks& mesh, const std::vector<UnwrappedVertex>& vertices,
                      const io::ChimneyAxis& axis, WallRowFiles& rows,
                      const ProgressCallback& progress) {
  const std::size_t n = vertices.size(), total = mesh.counts().faces;
  std::size_t seam = 0;
  const auto corner = [&](int i, int turns) {
    const UnwrappedVertex& u = vertices[static_cast<std::size_t>(i)];
    const double radius = axis.RadiusAt(u.v_m);
    WallCorner c;
    c.uv_m = {u.theta * radius + turns * 2 * M_PI * radius, u.v_m};
    c.radial_m = u.radial_m;
    c.value = u.value;
    for (int k = 0; k < 3; ++k) c.rgb[k] = u.rgb[k];
    return c;
  };
  mesh.ForEachFaceBlock([&](std::size_t first, const std::vector<Eigen::Vector3i>& faces,
                            const std::vector<Eigen::Vector2f>& corner_uv) {
    ReportProgress(progress, {"bins", first, total});
    // OBJ's vt has y up; the texture is uploaded top row first.
    const auto textured = [&](WallCorner c, std::size_t face, int k) {
      if (!corner_uv.empty()) {
        const Eigen::Vector2f& t = corner_uv[3 * face + static_cast<std::size_t>(k)];
        c.tex[0] = t.x();
        c.tex[1] = 1 - t.y();
      }
      return c;
    };
    for (std::size_t k = 0; k < faces.size(); ++k) {
      const Eigen::Vector3i& f = faces[k];
      if (f.minCoeff() < 0 || static_cast<std::size_t>(f.maxCoeff()) >= n)
        throw InputError(mesh.name() + ": face " + std::to_string(first + k) +
                         " refers to a vertex that does not exist (the mesh has " +
                         std::to_string(n) + " vertices)");
      const double theta[3] = {vertices[f[0]].theta, vertices[f[1]].theta, vertices[f[2]].theta};
      int turns[2][3];
      const int copies = recon::SeamCopies(theta, turns);
      seam += copies > 1 ? 1 : 0;
      for (int c = 0; c < copies; ++c) {
        WallCorner corners[3];
        for (int j = 0; j < 3; ++j) corners[j] = textured(corner(f[j], turns[c][j]), k, j);
        rows.Add(corners);
      }
    }
  });
  ReportProgress(progress, {"bins", total, total});
  rows.Finish();
  return seam;
}

// The mesh with each vertex's deviation (mm) as a point scalar, for ParaView:
// the whole mesh in memory, so only when asked for.
void WriteDeviationVtp(const io::MeshBlocks& blocks, const std::vector<UnwrappedVertex>& vertices,
                       const std::string& path) {
  io::Mesh mesh;
  mesh.vertices.resize(vertices.size());
  if (blocks.has_colour()) mesh.colors.resize(vertices.size());
  blocks.ForEachVertexBlock([&](std::size_t first, const std::vector<Eigen::Vector3f>& p,
                                const std::vector<io::MeshBlocks::Rgb>& rgb) {
    std::copy(p.begin(), p.end(), mesh.vertices.begin() + static_cast<std::ptrdiff_t>(first));
    if (!mesh.colors.empty())
      std::copy(rgb.begin(), rgb.end(), mesh.colors.begin() + static_cast<std::ptrdiff_t>(first));
  });
  blocks.ForEachFaceBlock([&](std::size_t, const std::vector<Eigen::Vector3i>& faces,
                              const std::vector<Eigen::Vector2f>&) {
    mesh.faces.insert(mesh.faces.end(), faces.begin(), faces.end());
  });
  vtk::PointScalar deviation{"deviation_mm", {}};
  deviation.values.reserve(vertices.size());
  for (const UnwrappedVertex& v : vertices) deviation.values.push_back(v.value);
  vtk::WriteVtp(path, mesh, {deviation});
}

}  // namespace

std::string WallOrthoimageOptions::Check() const {
  if (width_px < 0) return "--width must be positive";
  if (width_px == 0 && !(mm_per_px > 0)) return "--mm-per-px must be positive";
  if (tile.width < 16 || tile.height < 16) return "tiles must be at least 16 x 16 px";
  if (std::string error = deviation.Check(); !error.empty()) return error;
  if (!(range_mm > 0)) return "--range-mm must be positive";
  return {};
}

WallOrthoimageSummary RenderWallOrthoimage(const io::Mesh& mesh, const std::string& out_dir,
                                           const WallOrthoimageOptions& o) {
  if (const std::string error = mesh.Check(); !error.empty()) throw InputError("mesh: " + error);
  return RenderWallOrthoimage(io::MeshInMemory(mesh), out_dir, o);
}

namespace {

WallOrthoimageSummary RenderWall(const io::MeshBlocks& mesh, const std::string& out_dir,
                                 const WallOrthoimageOptions& o) {
  const Clock::time_point start = Clock::now();
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  const io::PlyCounts counts = mesh.counts();
  if (counts.vertices == 0) throw InputError(mesh.name() + ": the mesh to unwrap is empty");
  if (counts.faces == 0)
    throw InputError(mesh.name() +
                     ": the mesh has no faces (a point cloud?); unwrap a surface mesh such as "
                     "flue fast's mesh.ply");
  WallOrthoimageSummary summary;

  ReportProgress(o.progress, {"axis", 0, 1});
  recon::AxisFitOptions fit;
  fit.cone = o.cone;
  if (o.axis) {
    summary.axis = *o.axis;
  } else {
    try {
      summary.axis = recon::FitChimneyAxis(AxisFitPoints(mesh, fit.max_points), fit, &summary.fit);
    } catch (const InputError& e) {
      throw InputError(mesh.name() + ": " + e.what());  // the fit does not know the file
    }
  }
  std::vector<recon::WallSample> samples;
  std::vector<UnwrappedVertex> vertices = UnwrapVertices(mesh, summary.axis, &samples);
  summary.faces = counts.faces;
  summary.seconds_fit = SecondsSince(start);

  ReportProgress(o.progress, {"deviation", 0, 1});
  const Clock::time_point deviation_start = Clock::now();
  double v_min = 0, v_max = 0;
  {
    const std::vector<double> deviation_m = recon::WallDeviation(
        std::move(samples), summary.axis.radius_m, o.deviation, &summary.deviation);
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      vertices[i].value = static_cast<float>(1000 * deviation_m[i]);
      v_min = std::min(v_min, vertices[i].v_m);
      v_max = std::max(v_max, vertices[i].v_m);
    }
  }
  summary.seconds_deviation = SecondsSince(deviation_start);

  const double width_m = 2 * M_PI * summary.axis.radius_m;
  summary.mm_per_px = o.width_px > 0 ? 1000 * width_m / o.width_px : o.mm_per_px;
  if (width_m / summary.mm_per_px * 1000 > 2e9 || (v_max - v_min) / summary.mm_per_px * 1000 > 2e9)
    throw InputError("the wall is too large for this scale; choose a coarser --mm-per-px");
  const render::WallImage image = render::FitWallImage(width_m, v_min, v_max, summary.mm_per_px);
  summary.width_px = image.width_px;
  summary.height_px = image.height_px;

  const Clock::time_point render_start = Clock::now();
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw IoError(out_dir + ": cannot create: " + ec.message());
  const render::TileGrid grid{o.tile.width, o.tile.height, image.width_px, image.height_px};
  // A textured mesh (flue fast's atlas) takes its colour from the texture.
  cv::Mat texture;
  if (const std::string path = mesh.texture(); !path.empty()) {
    texture = cv::imread(path, cv::IMREAD_COLOR);
    if (texture.empty()) throw InputError(path + ": cannot read the mesh's texture image");
  }
  WallRowFiles rows(out_dir + "/.rows", image, grid, mesh.has_colour(), !texture.empty());
  summary.seam_faces = SortFaces(mesh, vertices, summary.axis, rows, o.progress);
  if (o.vtp) WriteDeviationVtp(mesh, vertices, out_dir + "/wall.vtp");
  vertices = {};
  const std::unique_ptr<render::GlContext> context = render::CreateGlContext(o.backend);
  summary.gl = context->description();
  render::GlTileRenderer renderer(*context, o.tile);
  renderer.SetTexture(texture);
  RenderedWall rendered(rows, image, grid, renderer);

  const nlohmann::json description = {{"mm_per_px", summary.mm_per_px},
                                      {"u_min_m", image.u_min_m},
                                      {"v_max_m", image.v_max_m},
                                      {"theta_origin", "see wall.json"}};
  io::TiledTiffOptions tiff;
  tiff.description = description.dump();
  const auto tiff_source = [&](bool value) {
    return [&rendered, &tiff, &image, value](int tx, int ty) {
      const cv::Rect region =
          cv::Rect(tx * tiff.tile_px, ty * tiff.tile_px, tiff.tile_px, tiff.tile_px) &
          cv::Rect(0, 0, image.width_px, image.height_px);
      return value ? rendered.Value(region) : rendered.Colour(region);
    };
  };
  const auto stage = [&](const char* name) {
    return [&o, name](const Progress& p) {
      return !o.progress || o.progress({name, p.done, p.total});
    };
  };
  tiff.compression = io::TiffCompression::kJpeg;
  tiff.progress = stage("colour.tif");
  io::WriteTiledTiff(out_dir + "/colour.tif", image.width_px, image.height_px, CV_8UC3,
                     tiff_source(false), tiff);
  rendered.Restart();
  tiff.compression = io::TiffCompression::kDeflate;
  tiff.progress = stage("deviation_mm.tif");
  io::WriteTiledTiff(out_dir + "/deviation_mm.tif", image.width_px, image.height_px, CV_32FC1,
                     tiff_source(true), tiff);
  const cv::Size size(image.width_px, image.height_px);
  if (o.deep_zoom) {
    io::DeepZoomOptions dzi;
    rendered.Restart();
    dzi.progress = stage("colour.dzi");
    io::WriteDeepZoom(
        out_dir + "/colour", size, CV_8UC3, [&](const cv::Rect& r) { return rendered.Colour(r); },
        dzi);
    rendered.Restart();
    dzi.progress = stage("deviation.dzi");
    io::WriteDeepZoom(
        out_dir + "/deviation", size, CV_8UC3,
        [&](const cv::Rect& r) { return recon::TurboDeviation(rendered.Value(r), o.range_mm); },
        dzi);
  }
  const std::string legend = out_dir + "/deviation_legend.png";
  if (!cv::imwrite(legend, recon::DeviationLegend(400, o.range_mm)))
    throw IoError(legend + ": cannot write");
  summary.tiles_rendered = rendered.rendered();
  summary.seconds_render = SecondsSince(render_start);
  summary.seconds_total = SecondsSince(start);

  io::WallImageGrid& wall = summary.grid;
  wall.folder = out_dir;
  wall.axis = summary.axis;
  wall.mm_per_px = summary.mm_per_px;
  wall.width_px = image.width_px;
  wall.height_px = image.height_px;
  wall.u_min_m = image.u_min_m;
  wall.v_min_m = v_min;
  wall.v_max_m = image.v_max_m;
  wall.deviation_range_mm = o.range_mm;
  if (o.deep_zoom) {
    wall.colour_dzi = out_dir + "/colour.dzi";
    wall.deviation_dzi = out_dir + "/deviation.dzi";
  }
  summary.axis_given = o.axis.has_value();
  summary.vertices = counts.vertices;
  summary.has_colour = mesh.has_colour();
  summary.texture = mesh.texture();
  summary.deviation_options = o.deviation;
  summary.deep_zoom = o.deep_zoom;
  summary.face_row_entries = rows.entries();
  summary.backend = render::ToString(o.backend);
  summary.tile = o.tile;
  WriteWallJson(out_dir + "/wall.json", summary);
  return summary;
}

}  // namespace

WallOrthoimageSummary RenderWallOrthoimage(const io::MeshBlocks& mesh, const std::string& out_dir,
                                           const WallOrthoimageOptions& o) {
  // A bad mesh found late (a face past the vertices, in the face pass) leaves
  // no half-written folder behind.
  std::error_code ec;
  const bool existed = std::filesystem::exists(out_dir, ec);
  try {
    return RenderWall(mesh, out_dir, o);
  } catch (const InputError&) {
    if (!existed) std::filesystem::remove_all(out_dir, ec);
    throw;
  }
}

void WriteWallJson(const std::string& path, const WallOrthoimageSummary& s) {
  nlohmann::json layers = {{"colour", "colour.tif"},
                           {"deviation_mm", "deviation_mm.tif"},
                           {"deviation_legend", "deviation_legend.png"}};
  if (s.deep_zoom) {
    layers["colour_dzi"] = "colour.dzi";
    layers["deviation_dzi"] = "deviation.dzi";
  }
  nlohmann::json j;
  j["deviation"] = {{"smoothing_m", s.deviation_options.smoothing_m},
                    {"robust_threshold_m", s.deviation_options.robust_threshold_m},
                    {"cg_iterations", s.deviation.cg_iterations},
                    {"outlier_vertices", s.deviation.outliers},
                    {"grid", {s.deviation.grid_columns, s.deviation.grid_rows}},
                    {"grid_cell_m", s.deviation_options.grid_cell_m},
                    {"section_profile_bins", s.deviation.profile_bins},
                    {"sign", "+ deeper (away from the axis)"}};
  j["mesh"] = {{"vertices", s.vertices},
               {"faces", s.faces},
               {"seam_faces", s.seam_faces},
               {"has_colour", s.has_colour},
               {"texture", s.texture}};
  j["fit"] = {
      {"given", s.axis_given}, {"inlier_fraction", s.fit.inlier_fraction}, {"rms_m", s.fit.rms_m}};
  j["render"] = {{"gl", s.gl},
                 {"backend", s.backend},
                 {"tile_px", {s.tile.width, s.tile.height}},
                 {"tiles_rendered", s.tiles_rendered},
                 {"face_row_entries", s.face_row_entries}};
  j["seconds"] = {{"fit", s.seconds_fit},
                  {"deviation", s.seconds_deviation},
                  {"render_and_write", s.seconds_render},
                  {"total", s.seconds_total}};
  io::WriteWallFile(path, s.grid, layers, j);
}

}  // namespace flue::pipeline
