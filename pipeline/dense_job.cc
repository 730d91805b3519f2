// The dense job's stages (dense_job.h) as one class: they share the
// workspace, its state file and the checks between stages, which a reader
// follows best in order in one file (about 600 lines); its options, the
// export and the fast map's model, the bands' merge, the CPU stereo and flue's
// mesher live beside it (dense_summary, dense_export, dense_bands,
// reconstruction/dense_fusion, dense_mesh).

#include "pipeline/dense_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <unordered_map>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/colmap_database.h"
#include "io/colmap_model.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/mesh.h"
#include "io/project_db.h"
#include "io/stopwatch.h"
#include "io/subprocess.h"
#include "pipeline/dense_export.h"
#include "pipeline/dense_mesh.h"
#include "reconstruction/trajectory_error.h"

namespace flue::pipeline {
namespace fs = std::filesystem;
namespace {

constexpr const char* kStateFile = "flue_dense.json";

// What flue_dense.json records: which flight and export the workspace holds,
// and the stages completed, in order.
struct State {
  std::string flight;
  int every_nth = 0;
  std::string band;  // BandText of the camera heights exported
  std::string backend;
  std::string sparse = "colmap";  // or the flue fast output the sparse model came from
  std::string mesher = "poisson";
  nlohmann::json completed = nlohmann::json::object();  // stage -> {seconds, finished}
};

State LoadState(const std::string& path) {
  State s;
  if (!fs::exists(path)) return s;
  const nlohmann::json j = io::ReadJsonFile(path);
  try {
    s.flight = j.at("flight").get<std::string>();
    s.every_nth = j.at("every_nth").get<int>();
    s.band = j.value("band", BandText({}));
    s.backend = j.value("backend", "");
    s.sparse = j.value("sparse", "colmap");  // workspaces from before --from-fast
    s.mesher = j.value("mesher", "poisson");
    s.completed = j.at("completed");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not a flue dense workspace state (" + e.what() +
                     "); remove it to start over");
  }
  return s;
}

void SaveState(const std::string& path, const State& s) {
  nlohmann::json j;
  j["flight"] = s.flight;
  j["every_nth"] = s.every_nth;
  j["band"] = s.band;
  j["backend"] = s.backend;
  j["sparse"] = s.sparse;
  j["mesher"] = s.mesher;
  j["completed"] = s.completed;
  // Written to a temporary file and renamed, so a kill never leaves half a file.
  io::WriteJsonFile(path + ".tmp", j);
  std::error_code ec;
  fs::rename(path + ".tmp", path, ec);
  if (ec) throw IoError(path + ": cannot write: " + ec.message());
}

// "[12/80]" (feature extraction, undistortion, fusion) or "view 12 / 80"
// (patch match): progress within a COLMAP stage.
bool ParseProgress(std::string_view line, std::size_t* done, std::size_t* total) {
  static const std::regex kFraction(
      R"re(\[(\d+)\s*/\s*(\d+)\]|(?:view|image)\s+(\d+)\s*/\s*(\d+))re");
  std::cmatch m;
  if (!std::regex_search(line.begin(), line.end(), m, kFraction)) return false;
  const int a = m[1].matched ? 1 : 3;
  *done = std::stoul(m[a].str());
  *total = std::stoul(m[a + 1].str());
  return *total > 0;
}

// COLMAP's camera centres of the exported stereo pairs (cam0's) and the
// known ones, with the ratio of the calibrated baseline to COLMAP's mean
// distance between each pair's two centres: COLMAP's scale error.
struct CentreMatch {
  std::vector<Eigen::Vector3d> colmap, known;
  double baseline_scale = 0;  // calibrated / COLMAP's; 0 when no pair is registered
};

CentreMatch MatchCentres(const io::ColmapModel& exported, const io::ColmapModel& model,
                         double baseline_m) {
  std::unordered_map<std::string, const io::ColmapImage*> by_name;
  for (const io::ColmapImage& image : model.images) by_name.emplace(image.name, &image);
  CentreMatch m;
  double sum = 0;
  for (std::size_t i = 0; i + 1 < exported.images.size(); i += 2) {
    const auto a = by_name.find(exported.images[i].name);
    const auto b = by_name.find(exported.images[i + 1].name);
    if (a == by_name.end() || b == by_name.end()) continue;
    const Eigen::Vector3d c0 = a->second->cam_from_world.inverse().translation();
    sum += (b->second->cam_from_world.inverse().translation() - c0).norm();
    m.colmap.push_back(c0);
    m.known.push_back(exported.images[i].cam_from_world.inverse().translation());
  }
  if (sum > 0) m.baseline_scale = baseline_m * static_cast<double>(m.colmap.size()) / sum;
  return m;
}

class Job {
 public:
  Job(const io::Dataset& flight, std::string workspace, const DenseJobOptions& o,
      const HeightBand& band)
      : flight_(flight), ws_(std::move(workspace)), o_(o), band_(band) {}

  DenseJobSummary Run();

 private:
  std::string Path(const std::string& relative) const { return ws_ + "/" + relative; }
  void Colmap(const std::string& stage, std::vector<std::string> args);
  [[noreturn]] void Fail(const std::string& stage, const std::string& what) const {
    std::string message = "dense stage " + stage + ": " + what;
    const std::string log = Path("logs/" + stage + ".log");
    if (fs::exists(log)) message += "; see " + log;
    throw Error(message);
  }
  bool DetectCuda();
  void RunStage(const std::string& name);
  void RunCpuStereo();
  io::ColmapModel Exported() const { return io::ReadColmapText(Path("sparse/export")); }
  void CheckRefinement();
  // The model the dense stages start from: the refined one unless its check
  // rejected it.
  std::string DenseInputModel() const;
  void Import();

  const io::Dataset& flight_;
  std::string ws_;
  const DenseJobOptions& o_;
  HeightBand band_;
  DenseJobSummary summary_;
  std::string threads_;
};

void Job::Colmap(const std::string& stage, std::vector<std::string> args) {
  io::ProcessOptions p;
  p.argv = {o_.colmap};
  p.argv.insert(p.argv.end(), args.begin(), args.end());
  p.log_path = Path("logs/" + stage + ".log");
  {
    std::ofstream log(p.log_path, std::ios::app);
    log << "# flue dense: running";
    for (const std::string& a : p.argv) log << " " << a;
    log << "\n";
  }
  std::size_t done = 0, total = 0;
  const auto on_line = [&](std::string_view line) { ParseProgress(line, &done, &total); };
  const auto keep_going = [&] { return !o_.progress || o_.progress({stage, done, total}); };
  io::ProcessResult r;
  try {
    r = io::RunProcess(p, on_line, keep_going);
  } catch (const InputError& e) {
    Fail(stage, std::string(e.what()) +
                    " (install COLMAP, e.g. apt install colmap, or give its path with --colmap)");
  }
  if (!r.ok()) {
    std::string what = r.signal != 0 ? "COLMAP was killed by signal " + std::to_string(r.signal)
                                     : "COLMAP exited with code " + std::to_string(r.exit_code);
    if (!r.last_line.empty()) what += " (last line: " + r.last_line + ")";
    Fail(stage, what);
  }
}

bool Job::DetectCuda() {
  io::ProcessOptions p;
  p.argv = {o_.colmap, "-h"};
  p.log_path = Path("logs/colmap_version.log");
  bool without = false, with = false;
  try {
    const io::ProcessResult r = io::RunProcess(p, [&](std::string_view line) {
      without = without || line.find("without CUDA") != std::string_view::npos;
      with = with || line.find("with CUDA") != std::string_view::npos;
    });
    (void)r;  // `colmap -h` exits 0 or 1 depending on the version; the banner is what counts
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) +
                     ": the dense job runs COLMAP (apt install colmap, or --colmap PATH)");
  }
  return with && !without;
}

void Job::RunStage(const std::string& name) {
  const std::string db = Path("database.db");
  if (name == "export") {
    const DenseExport e = ExportFlight(flight_, ws_, o_.every_nth, band_, o_.progress);
    if (!e.skipped.empty() && o_.on_stage)
      o_.on_stage("export: " + std::to_string(e.skipped.size()) + " frames without a pose skipped");
  } else if (name == "fast_model") {
    const FastModelSummary m = WriteFastModel(Exported(), o_.from_fast + "/sparse",
                                              Path("sparse/fast"), o_.fast_max_depth_m);
    if (o_.on_stage)
      o_.on_stage("fast_model: " + std::to_string(m.points) + " points of " + o_.from_fast +
                  "/sparse, " + std::to_string(m.observations) + " observations in " +
                  std::to_string(m.images) + " images");
  } else if (name == "feature_extractor") {
    fs::remove(db);  // a rerun starts from a clean database
    const io::ColmapModel exported = Exported();
    Colmap(name, {"feature_extractor", "--database_path", db, "--image_path", Path("images"),
                  "--ImageReader.single_camera_per_folder", "1", "--ImageReader.camera_model",
                  io::ToColmapCamera(exported.cameras[0]).model, "--SiftExtraction.use_gpu", "0",
                  "--SiftExtraction.num_threads", threads_, "--SiftExtraction.max_num_features",
                  std::to_string(o_.sift_features)});
    io::WriteColmapText(Path("sparse/known"), KnownModel(exported, db));
  } else if (name == "matcher") {
    const std::size_t pairs =
        WriteMatchPairs(Exported(), Path("pairs.txt"), o_.pair_depth_m, o_.max_pairs_per_image);
    if (o_.on_stage) o_.on_stage("matcher: " + std::to_string(pairs) + " image pairs");
    Colmap(name, {"matches_importer", "--database_path", db, "--match_list_path", Path("pairs.txt"),
                  "--match_type", "pairs", "--SiftMatching.use_gpu", "0",
                  "--SiftMatching.num_threads", threads_});
    if (io::ColmapDatabase(db).VerifiedPairs() == 0)
      Fail(name, "no image pair has geometrically verified matches");
  } else if (name == "point_triangulator" || name == "bundle_adjuster") {
    const bool triangulate = name == "point_triangulator";
    const std::string in = Path(triangulate ? "sparse/known" : "sparse/triangulated");
    const std::string out = Path(triangulate ? "sparse/triangulated" : "sparse/refined");
    fs::create_directories(out);
    // A rerun must not read a stale model.
    for (const char* f : {"cameras.bin", "images.bin", "points3D.bin"}) fs::remove(out + "/" + f);
    if (triangulate) {
      Colmap(name,
             {"point_triangulator", "--database_path", db, "--image_path", Path("images"),
              "--input_path", in, "--output_path", out, "--Mapper.ba_refine_focal_length", "0",
              "--Mapper.ba_refine_principal_point", "0", "--Mapper.ba_refine_extra_params", "0",
              // A stereo pair's two-view tracks have the calibrated baseline.
              "--Mapper.tri_ignore_two_view_tracks", "0", "--Mapper.num_threads", threads_});
    } else {
      Colmap(name, {"bundle_adjuster", "--input_path", in, "--output_path", out,
                    "--BundleAdjustment.refine_focal_length", "1",
                    "--BundleAdjustment.refine_principal_point", "0",
                    "--BundleAdjustment.refine_extra_params", "1"});
    }
    std::size_t points = 0;
    try {
      points = io::ReadColmapModel(out).points.size();
    } catch (const Error& e) {
      Fail(name, std::string("its model cannot be read: ") + e.what());
    }
    if (points == 0) Fail(name, "the model has no 3D points");
    if (!triangulate) CheckRefinement();
  } else if (name == "image_undistorter") {
    Colmap(name, {"image_undistorter", "--image_path", Path("images"), "--input_path",
                  DenseInputModel(), "--output_path", Path("dense"), "--output_type", "COLMAP"});
    if (!fs::exists(Path("dense/sparse")) || fs::is_empty(Path("dense/images")))
      Fail(name, "dense/ has no undistorted images");
  } else if (name == "patch_match_stereo") {
    Colmap(name, {"patch_match_stereo", "--workspace_path", Path("dense"), "--workspace_format",
                  "COLMAP", "--PatchMatchStereo.geom_consistency", "true"});
    std::size_t maps = 0;
    for (const auto& entry : fs::directory_iterator(Path("dense/stereo/depth_maps")))
      maps += entry.path().string().ends_with(".geometric.bin") ? 1 : 0;
    if (maps == 0) Fail(name, "no geometric depth maps were written");
  } else if (name == "stereo_fusion" || name == "cpu_stereo") {
    if (name == "stereo_fusion") {
      Colmap(name,
             {"stereo_fusion", "--workspace_path", Path("dense"), "--workspace_format", "COLMAP",
              "--input_type", "geometric", "--output_path", Path("dense/fused.ply")});
    } else {
      RunCpuStereo();
    }
    // stereo_fusion without depth maps writes an empty PLY and exits 0.
    if (!fs::exists(Path("dense/fused.ply")) ||
        io::ReadPlyCounts(Path("dense/fused.ply")).vertices == 0)
      Fail(name, "dense/fused.ply has no points");
  } else if (name == "flue_mesher") {
    const DenseMeshSummary m =
        MeshDenseFile(Path("dense/fused.ply"), Path(DenseMeshFile(DenseMesher::kFlue)),
                      Path("dense/flue_mesher.json"), o_.mesh);
    if (m.faces == 0) Fail(name, DenseMeshFile(DenseMesher::kFlue) + " has no faces");
  } else if (name == "poisson_mesher") {
    Colmap(name, {"poisson_mesher", "--input_path", Path("dense/fused.ply"), "--output_path",
                  Path("dense/meshed-poisson.ply"), "--PoissonMeshing.depth",
                  std::to_string(o_.poisson_depth), "--PoissonMeshing.trim",
                  std::to_string(o_.poisson_trim), "--PoissonMeshing.num_threads", threads_});
    if (!fs::exists(Path("dense/meshed-poisson.ply")) ||
        io::ReadPlyCounts(Path("dense/meshed-poisson.ply")).faces == 0)
      Fail(name, "dense/meshed-poisson.ply has no faces");
    // Screened Poisson can write a vertex that is not finite (it did on the
    // demo's flight), which flue unwrap and other tools refuse: it goes, with
    // its faces, and the stage's log says how many.
    io::Mesh mesh = io::ReadPly(Path("dense/meshed-poisson.ply"));
    if (const std::size_t dropped = io::DropNonFiniteVertices(mesh); dropped > 0) {
      io::WritePly(Path("dense/meshed-poisson.ply.tmp"), mesh);
      fs::rename(Path("dense/meshed-poisson.ply.tmp"), Path("dense/meshed-poisson.ply"));
      std::ofstream(Path("logs/" + name + ".log"), std::ios::app)
          << "flue: dropped " << dropped
          << " vertices that are not finite from dense/meshed-poisson.ply, with their faces\n";
    }
  } else if (name == "import") {
    Import();
  }
}

// COLMAP's bundle_adjuster frees every pose and the intrinsics, and nothing
// holds the stereo baseline: with few points it drifts. On the simulated
// mock-up (713 points for 40 images) it moved the focal lengths by 19 % and
// the scale by 15 %. Such a refinement is kept for inspection but not used.
void Job::CheckRefinement() {
  const RefinementCheck check = pipeline::CheckRefinement(
      Exported(), io::ReadColmapText(Path("sparse/known")),
      io::ReadColmapModel(Path("sparse/refined")), flight_.Rig()->BaselineM(), o_);
  nlohmann::json j;
  j["accepted"] = check.accepted;
  j["reasons"] = check.reasons;
  j["max_focal_change"] = check.max_focal_change;
  j["baseline_scale"] = check.baseline_scale;
  io::WriteJsonFile(Path("sparse/refined/flue_check.json"), j);
  if (!check.accepted && o_.on_stage) {
    std::string line = "bundle_adjuster: refinement not used (";
    for (std::size_t i = 0; i < check.reasons.size(); ++i)
      line += (i ? "; " : "") + check.reasons[i];
    o_.on_stage(line + "); the dense stages start from sparse/triangulated, the known poses");
  }
}

std::string Job::DenseInputModel() const {
  if (!o_.from_fast.empty()) return Path("sparse/fast");
  const std::string check = Path("sparse/refined/flue_check.json");
  if (fs::exists(check) && !io::ReadJsonFile(check).value("accepted", false))
    return Path("sparse/triangulated");
  return Path("sparse/refined");
}

void Job::RunCpuStereo() {
  // Every Nth stereo pair of the flight itself (not only the exported ones:
  // more views per wall point is what fills the cloud), at its known pose.
  const std::optional<io::StereoRig> rig = flight_.Rig();
  if (!rig) throw InputError(flight_.root + ": the flight has no stereo rig");
  const std::vector<PosedPair> pairs = SelectPairs(flight_, o_.cpu_every_nth, band_, nullptr);
  std::vector<Eigen::Isometry3d> world_from_cam0;
  for (const PosedPair& p : pairs) world_from_cam0.push_back(p.world_from_cam0);
  const recon::StereoPairSource images = [&](std::size_t k) {
    const io::StereoPair& pair = flight_.stereo_pairs[pairs[k].pair];
    return std::make_pair(flight_.cameras[0].frames.Load(pair.frame0),
                          flight_.cameras[1].frames.Load(pair.frame1));
  };
  recon::DenseFusionOptions fusion = o_.fusion;
  fusion.threads = o_.threads;
  recon::DenseFusionSummary s;
  const io::Mesh cloud =
      recon::FuseStereoDepth(*rig, world_from_cam0, images, fusion, o_.progress, &s);
  fs::create_directories(Path("dense"));
  io::WritePly(Path("dense/fused.ply"), cloud);
  nlohmann::json j = {{"views", s.views},
                      {"depth_pixels", s.depth_pixels},
                      {"consistent", s.consistent},
                      {"fused_points", s.fused},
                      {"seconds_depth", s.seconds_depth},
                      {"seconds_fusion", s.seconds_fusion},
                      {"voxel_m", fusion.voxel_m},
                      {"neighbours", fusion.neighbours},
                      {"min_consistent", fusion.min_consistent}};
  io::WriteJsonFile(Path("dense/cpu_stereo.json"), j);
}

void Job::Import() {
  const io::ColmapModel exported = Exported();
  // With a fast map the model is the export's own poses: nothing to compare.
  const bool fast = !o_.from_fast.empty();
  const io::ColmapModel refined = io::ReadColmapModel(DenseInputModel());
  CentreMatch m =
      fast ? CentreMatch{} : MatchCentres(exported, refined, flight_.Rig()->BaselineM());
  DenseImportSummary s;
  s.exported_images = exported.images.size();
  s.registered_images = refined.images.size();
  s.points3d = refined.points.size();
  s.cuda = summary_.cuda;
  s.backend = summary_.backend;
  // As in the paper: COLMAP's scale from the calibrated baseline, then
  // Horn's alignment to the known poses.
  if (m.colmap.size() >= 3) {
    for (Eigen::Vector3d& c : m.colmap) c *= m.baseline_scale;
    s.trajectory = recon::AbsoluteTrajectoryError(m.colmap, m.known);
    s.baseline_scale = m.baseline_scale;
  }
  const std::string check = Path("sparse/refined/flue_check.json");
  if (fs::exists(check)) s.refinement_check = io::ReadJsonFile(check);
  s.dense_input_model = fs::relative(DenseInputModel(), ws_).string();
  s.band = band_;
  for (std::size_t c = 0; c < refined.cameras.size(); ++c) {
    const io::ColmapCamera cc = io::ToColmapCamera(refined.cameras[c]);
    s.refined_cameras.push_back(
        {refined.camera_ids.empty() ? 0 : refined.camera_ids[c], cc.model, cc.params});
  }
  // Counts from the headers: the fused cloud of a real flight is hundreds of MB.
  s.fused_points = io::ReadPlyCounts(Path("dense/fused.ply")).vertices;
  s.mesh_file = DenseMeshFile(o_.mesher);
  s.sparse = fast ? fs::weakly_canonical(o_.from_fast).string() : "colmap";
  const io::PlyCounts mesh = io::ReadPlyCounts(Path(s.mesh_file));
  s.mesh_vertices = mesh.vertices;
  s.mesh_faces = mesh.faces;
  s.stages = LoadState(Path(kStateFile)).completed;
  io::WriteJsonFile(Path("summary.json"), ToJson(s));
  summary_.summary_path = Path("summary.json");
}

DenseJobSummary Job::Run() {
  if (const std::string e = o_.Check(); !e.empty()) throw InputError(e);
  std::error_code ec;
  fs::create_directories(Path("logs"), ec);
  if (ec) throw IoError(ws_ + ": cannot create the workspace: " + ec.message());
  threads_ = std::to_string(o_.threads);
  const std::string state_path = Path(kStateFile);
  State state = LoadState(state_path);
  const std::string root = fs::weakly_canonical(flight_.root).string();
  const bool fresh = o_.from == "export" || state.completed.empty();
  const std::string band = BandText(band_);
  if (!fresh && (state.flight != root || state.every_nth != o_.every_nth || state.band != band))
    throw InputError(ws_ + " holds the export of " + state.flight + " (--every " +
                     std::to_string(state.every_nth) + ", cameras at " + state.band + "), not of " +
                     root + " (--every " + std::to_string(o_.every_nth) + ", cameras at " + band +
                     "): use another workspace, or --from export to replace it");
  state.flight = root;
  state.every_nth = o_.every_nth;
  state.band = band;
  summary_.cuda = DetectCuda();
  const bool cpu =
      o_.backend == DenseBackend::kCpu || (o_.backend == DenseBackend::kAuto && !summary_.cuda);
  if (o_.backend == DenseBackend::kColmap && !summary_.cuda)
    throw InputError(o_.colmap +
                     " was built without CUDA, so patch_match_stereo cannot run: use --backend "
                     "cpu (or auto) for flue's CPU stereo path");
  summary_.backend = cpu ? "cpu" : "colmap";
  const std::vector<std::string> names = DenseStageNames(cpu, !o_.from_fast.empty(), o_.mesher);
  const auto index_of = [&](const std::string& name, const char* option) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      throw InputError(std::string(option) + " " + name + ": not a stage of this job (" + list +
                       ")");
    }
    return static_cast<std::size_t>(it - names.begin());
  };
  const std::size_t from = o_.from.empty() ? 0 : index_of(o_.from, "--from");
  const std::size_t until = o_.until.empty() ? names.size() - 1 : index_of(o_.until, "--until");
  // A changed backend redoes the dense stages; --from redoes its stage and what follows.
  std::size_t first_stale = o_.from.empty() ? names.size() : from;
  if (!state.backend.empty() && state.backend != summary_.backend)
    first_stale = std::min(first_stale, index_of("image_undistorter", "backend") + 1);
  state.backend = summary_.backend;
  // Another sparse source redoes everything after the export; another mesher its stage on.
  const std::string sparse =
      o_.from_fast.empty() ? "colmap" : fs::weakly_canonical(o_.from_fast).string();
  if (!state.completed.empty() && state.sparse != sparse)
    first_stale = std::min<std::size_t>(first_stale, 1);
  state.sparse = sparse;
  const std::string mesher = o_.mesher == DenseMesher::kFlue ? "flue" : "poisson";
  if (!state.completed.empty() && state.mesher != mesher)
    first_stale = std::min(first_stale, names.size() - 2);
  state.mesher = mesher;
  for (std::size_t i = first_stale; i < names.size(); ++i) state.completed.erase(names[i]);
  for (const char* other :
       {"patch_match_stereo", "stereo_fusion", "cpu_stereo", "fast_model", "feature_extractor",
        "matcher", "point_triangulator", "bundle_adjuster", "flue_mesher", "poisson_mesher"})
    if (std::find(names.begin(), names.end(), other) == names.end()) state.completed.erase(other);
  SaveState(state_path, state);

  // The project database, when given, records the job and its stages as they go.
  std::optional<io::ProjectDatabase> project;
  std::int64_t job = 0;
  if (!o_.project_db.empty()) {
    project.emplace(o_.project_db);
    job = project->StartJob("dense", fs::weakly_canonical(ws_).string(), root);
  }
  for (std::size_t i = 0; i <= until; ++i) {
    const std::string& name = names[i];
    DenseStageRecord record;
    record.name = name;
    if (state.completed.contains(name)) {
      record.seconds = state.completed[name].value("seconds", 0.0);
      if (o_.on_stage) o_.on_stage(name + ": done before, kept");
      if (project) project->FinishStage(project->StartStage(job, name, {}), "kept", record.seconds);
      summary_.stages.push_back(record);
      continue;
    }
    for (std::size_t later = i + 1; later < names.size(); ++later)
      state.completed.erase(names[later]);
    if (o_.on_stage) o_.on_stage(name);
    const std::string log = Path("logs/" + name + ".log");
    const std::int64_t stage = project ? project->StartStage(job, name, log) : 0;
    const auto start = SteadyClock::now();
    try {
      try {
        RunStage(name);
      } catch (const Cancelled&) {
        throw;
      } catch (const Error& e) {
        // Everything a stage's check throws names the stage (and its log).
        if (std::string_view(e.what()).starts_with("dense stage ")) throw;
        Fail(name, e.what());
      }
    } catch (const Cancelled&) {
      if (project) {
        project->FinishStage(stage, "cancelled", SecondsSince(start));
        project->FinishJob(job, "cancelled");
      }
      throw;
    } catch (const Error& e) {
      if (project) {
        project->FinishStage(stage, "failed", SecondsSince(start), e.what());
        project->FinishJob(job, "failed", e.what());
      }
      throw;
    }
    record.ran = true;
    record.seconds = SecondsSince(start);
    if (fs::exists(log)) record.log = "logs/" + name + ".log";
    if (project) project->FinishStage(stage, "done", record.seconds);
    state.completed[name] = {
        {"seconds", record.seconds},
        {"finished_unix_s",
         std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
             .count()}};
    SaveState(state_path, state);
    summary_.stages.push_back(record);
  }
  if (project) project->FinishJob(job, "done");
  return summary_;
}

}  // namespace

RefinementCheck CheckRefinement(const io::ColmapModel& exported, const io::ColmapModel& known,
                                const io::ColmapModel& refined, double baseline_m,
                                const DenseJobOptions& o) {
  // A model read from text has COLMAP's ids; one without them numbers from 1
  // (the ids once failed to match there, and the focal went unchecked).
  const auto id_of = [](const io::ColmapModel& m, std::size_t c) {
    return m.camera_ids.empty() ? static_cast<std::int64_t>(c + 1) : m.camera_ids[c];
  };
  RefinementCheck check;
  std::size_t compared = 0;
  for (std::size_t c = 0; c < refined.cameras.size(); ++c)
    for (std::size_t k = 0; k < known.cameras.size(); ++k) {
      if (id_of(known, k) != id_of(refined, c)) continue;
      const io::PinholeIntrinsics& a = known.cameras[k].intrinsics();
      const io::PinholeIntrinsics& b = refined.cameras[c].intrinsics();
      check.max_focal_change =
          std::max({check.max_focal_change, std::abs(b.fx / a.fx - 1), std::abs(b.fy / a.fy - 1)});
      ++compared;
    }
  check.baseline_scale = MatchCentres(exported, refined, baseline_m).baseline_scale;
  if (compared == 0) check.reasons.push_back("no refined camera matches a calibrated one");
  if (check.max_focal_change > o.max_focal_change)
    check.reasons.push_back("a focal length moved by " +
                            std::to_string(100 * check.max_focal_change) + " %");
  if (check.baseline_scale == 0 || std::abs(check.baseline_scale - 1) > o.max_scale_change)
    check.reasons.push_back(
        "the stereo baseline came out " +
        std::to_string(check.baseline_scale == 0 ? 0.0 : 100 / check.baseline_scale) +
        " % of the calibrated one");
  check.accepted = check.reasons.empty();
  return check;
}

DenseJobSummary RunDenseJob(const io::Dataset& flight, const std::string& workspace,
                            const DenseJobOptions& options) {
  if (options.bands <= 1) return Job(flight, workspace, options, {}).Run();
  if (const std::string e = options.Check(); !e.empty()) throw InputError(e);
  const std::vector<HeightBand> bands =
      SplitIntoBands(flight, options.bands, options.band_overlap_m);
  DenseJobSummary all;
  for (int k = 1; k <= options.bands; ++k) {
    if (options.band > 0 && k != options.band) continue;
    if (options.on_stage)
      options.on_stage("band " + std::to_string(k) + " of " + std::to_string(options.bands) + ": " +
                       BandText(bands[static_cast<std::size_t>(k - 1)]));
    DenseJobSummary s =
        Job(flight, BandWorkspace(workspace, k), options, bands[static_cast<std::size_t>(k - 1)])
            .Run();
    all.cuda = s.cuda;
    all.backend = s.backend;
    for (DenseStageRecord& r : s.stages) {
      r.name = "band " + std::to_string(k) + " " + r.name;
      all.stages.push_back(std::move(r));
    }
  }
  // The merge, once every band is done (a job array's last task, or a run
  // of all bands).
  bool complete = true;
  for (int k = 1; k <= options.bands; ++k)
    complete = complete && fs::exists(BandWorkspace(workspace, k) + "/summary.json");
  if (complete && (options.until.empty() || options.until == "import"))
    all.summary_path = MergeDenseBands(workspace, options.bands, options.band_overlap_m,
                                       DenseMeshFile(options.mesher));
  return all;
}

}  // namespace flue::pipeline
