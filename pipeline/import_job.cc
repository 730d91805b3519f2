// `flue import`: one pass over the recording, images to the encoder pool, the
// small streams (IMU rows, poses, frame times) kept in memory and written at the end.

#include "pipeline/import_job.h"

#include <charconv>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <thread>

#include "import/camera_info.h"
#include "import/cdr_reader.h"
#include "import/image_writer.h"
#include "import/recording.h"
#include "import/ros_image.h"
#include "import/ros_messages.h"
#include "import/tf_tree.h"
#include "io/dataset.h"
#include "io/error.h"
#include "io/frame_index.h"
#include "io/kalibr.h"
#include "io/pose_file.h"

namespace flue::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kProblemsPerTopic = 20;  // then counted, not listed

struct ImuRow {
  std::int64_t t_ns;
  std::array<double, 3> gyro, accel;
};

struct TopicState {
  const import::RecordingChannel* channel = nullptr;
  import::RosType type = import::RosType::kUnknown;
  ImportTopic stats;
  bool wanted = false;  // decoded (and, for images, written to staging)
  std::int64_t last_stamp = std::numeric_limits<std::int64_t>::min();
  std::size_t problems = 0;
  std::string stage_dir;
  std::string frame_id;     // of the first message decoded
  std::string child_frame;  // Odometry, TransformStamped: the first message's child frame
  std::vector<io::FrameRecord> frames;
  std::vector<ImuRow> imu;
  std::vector<io::StampedPose> poses;
  std::optional<import::RosCameraInfo> camera_info;  // the first one
  std::size_t transforms = 0;                        // TFMessage: transforms read
};

std::string Number(double v) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof(buffer), v).ptr;  // shortest exact
  return std::string(buffer, end);
}

void WriteImuCsv(const std::string& path, const std::vector<ImuRow>& rows) {
  std::ofstream out(path);
  out << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
         "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  for (const ImuRow& r : rows) {
    out << r.t_ns;
    for (double v : r.gyro) out << ',' << Number(v);
    for (double v : r.accel) out << ',' << Number(v);
    out << '\n';
  }
  if (!out.flush()) throw IoError(path + ": cannot write");
}

// Greedy matching in time order; returns pairs and counts what stays alone.
std::size_t PairFrames(const std::vector<io::FrameRecord>& a, const std::vector<io::FrameRecord>& b,
                       std::int64_t tolerance_ns, std::size_t& alone_a, std::size_t& alone_b) {
  std::size_t pairs = 0, j = 0;
  for (const io::FrameRecord& f : a) {
    while (j < b.size() && b[j].t_ns < f.t_ns - tolerance_ns) ++j;
    if (j < b.size() && std::abs(b[j].t_ns - f.t_ns) <= tolerance_ns) {
      ++pairs;
      ++j;
    }
  }
  alone_a = a.size() - pairs;
  alone_b = b.size() - pairs;
  return pairs;
}

int Threads(const ImportJobOptions& options) {
  if (options.encoder_threads > 0) return options.encoder_threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

class Importer {
 public:
  Importer(const std::string& recording, const std::string& out_dir,
           const ImportJobOptions& options)
      : path_(recording),
        out_(out_dir),
        options_(options),
        pool_(std::make_unique<import::ImageWriterPool>(Threads(options), options.png_compression,
                                                        4 * Threads(options))) {}

  ~Importer() {
    pool_.reset();  // its threads finish before the staging folder goes
    std::error_code ignored;
    fs::remove_all(fs::path(out_) / ".import", ignored);
  }

  ImportJobSummary Run() {
    const auto start = std::chrono::steady_clock::now();
    fs::create_directories(fs::path(out_) / ".import");
    import::RecordingReadOptions read;
    read.check_crc = options_.check_crc;
    read.progress = options_.progress;
    report_ = import::ReadRecording(path_, read,
                                    [this](const import::RecordedMessage& m) { OnMessage(m); });
    pool_->Finish();
    ImportJobSummary s;
    s.out_dir = out_;
    s.recording = Listing();
    Write(s);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    s.mb_per_s = s.seconds > 0 ? report_.file_bytes / 1e6 / s.seconds : 0;
    return s;
  }

 private:
  TopicState& State(const import::RecordedMessage& m) {
    TopicState& s = topics_[m.channel->id];
    if (s.channel) return s;
    s.channel = m.channel;
    s.type = import::RosTypeOf(m.channel->schema_name);
    const std::string& topic = m.channel->topic;
    const bool both_cams = !options_.cam0_topic.empty() && !options_.cam1_topic.empty();
    using import::RosType;
    if (import::IsImageType(s.type))
      s.wanted = !both_cams || topic == options_.cam0_topic || topic == options_.cam1_topic;
    else if (s.type == RosType::kImu)
      s.wanted = options_.imu_topic.empty() || topic == options_.imu_topic;
    else
      s.wanted = import::IsPoseType(s.type) || s.type == RosType::kCameraInfo ||
                 s.type == RosType::kTfMessage;
    s.wanted = s.wanted && import::IsKnownEncoding(m.channel->message_encoding);
    if (s.wanted && import::IsImageType(s.type)) {
      s.stage_dir = (fs::path(out_) / ".import" / std::to_string(m.channel->id)).string();
      fs::create_directories(fs::path(s.stage_dir) / "data");
    }
    return s;
  }

  void Problem(TopicState& s, const import::RecordedMessage& m, const std::string& what) {
    ++s.stats.skipped;
    if (++s.problems <= kProblemsPerTopic) problems_.Error(m.Place(path_), what + "; skipped");
  }

  // Header stamps must increase on a topic (EuRoC's data.csv and trajectories need it).
  bool Accept(TopicState& s, const import::RecordedMessage& m, std::int64_t stamp) {
    if (stamp <= s.last_stamp) {
      Problem(s, m,
              "header stamp " + std::to_string(stamp) + " ns is not after the previous one, " +
                  std::to_string(s.last_stamp) + " ns (timestamps going backwards)");
      return false;
    }
    s.last_stamp = stamp;
    return true;
  }

  void OnMessage(const import::RecordedMessage& m) {
    TopicState& s = State(m);
    if (s.stats.messages++ == 0) s.stats.first_ns = m.log_time_ns;
    s.stats.first_ns = std::min(s.stats.first_ns, m.log_time_ns);
    s.stats.last_ns = std::max(s.stats.last_ns, m.log_time_ns);
    if (!s.wanted) return;
    try {
      Decode(s, m, import::DecodeMessage(s.type, m.channel->message_encoding, m.data));
    } catch (const InputError& e) {
      Problem(s, m, e.what());
    }
  }

  void Decode(TopicState& s, const import::RecordedMessage& m, const import::RosMessage& msg) {
    using import::RosType;
    if (s.frame_id.empty()) s.frame_id = msg.header().frame_id;
    if (s.type == RosType::kImage || s.type == RosType::kCompressedImage) {
      std::int64_t stamp = 0;
      cv::Mat pixels;
      std::vector<std::uint8_t> png;
      if (s.type == RosType::kImage) {
        pixels = import::ImageToMat(msg.image);
        stamp = msg.image.header.StampNs();
      } else {
        png = import::CompressedToPng(msg.compressed, options_.png_compression);
        stamp = msg.compressed.header.StampNs();
      }
      if (!Accept(s, m, stamp)) return;
      const std::string name = std::to_string(stamp) + ".png";
      const std::string file = s.stage_dir + "/data/" + name;
      if (pixels.empty())
        pool_->WriteBytes(file, std::move(png));
      else
        pool_->WritePng(file, std::move(pixels));
      s.frames.push_back({stamp, name, 0});
    } else if (s.type == RosType::kImu) {
      const import::RosImu& imu = msg.imu;
      if (Accept(s, m, imu.header.StampNs()))
        s.imu.push_back({imu.header.StampNs(), imu.angular_velocity, imu.linear_acceleration});
    } else if (s.type == RosType::kCameraInfo) {
      if (!s.camera_info) s.camera_info = msg.camera_info;
      ++s.stats.imported;
    } else if (s.type == RosType::kTfMessage) {
      const bool is_static = IsStaticTf(s.channel->topic);
      for (const import::RosPose& t : msg.tf.transforms) {
        const std::optional<Eigen::Isometry3d> x =
            import::ToIsometry(t.position, t.orientation_xyzw);
        if (!x) {
          Problem(s, m,
                  "transform " + t.header.frame_id + " -> " + t.child_frame_id +
                      " has a zero or non-finite quaternion or translation");
          continue;
        }
        ++s.transforms;
        if (is_static)
          tf_.AddStatic(t.header.frame_id, t.child_frame_id, *x);
        else if (!options_.tf_world.empty() &&
                 !tf_.AddDynamic(t.header.frame_id, t.child_frame_id, t.header.StampNs(), *x))
          Problem(s, m,
                  "transform " + t.header.frame_id + " -> " + t.child_frame_id + " at " +
                      std::to_string(t.header.StampNs()) +
                      " ns is not after the previous one on that edge");
      }
    } else {
      const io::StampedPose pose = import::ToStampedPose(msg.pose);
      if (s.child_frame.empty()) s.child_frame = msg.pose.child_frame_id;
      if (Accept(s, m, pose.t_ns)) s.poses.push_back(pose);
    }
  }

  RecordingListing Listing() {
    RecordingListing l;
    l.path = path_;
    DescribeRecording(report_, l);
    for (const auto& [id, channel] : report_.channels) {
      TopicState& s = topics_[id];
      if (!s.channel) s.channel = &channel;  // a channel without messages
      s.stats.topic = channel.topic;
      s.stats.type = channel.schema_name;
      s.stats.encoding = channel.message_encoding;
      const ImportTopic& t = s.stats;
      if (t.messages > 1 && t.last_ns > t.first_ns)
        s.stats.rate_hz = (t.messages - 1) * 1e9 / static_cast<double>(t.last_ns - t.first_ns);
      if (s.problems > kProblemsPerTopic)
        problems_.Error(
            path_ + ": " + channel.topic,
            std::to_string(s.problems - kProblemsPerTopic) + " more problems not listed");
      l.topics.push_back(s.stats);
      if (t.messages > 0 && (l.start_ns == 0 || t.first_ns < l.start_ns)) l.start_ns = t.first_ns;
      l.end_ns = std::max(l.end_ns, t.last_ns);
    }
    CameraHeights(l);
    ChooseTopics(options_, l);  // problems_ join l's in Write, after the writing's own
    return l;
  }

  // Each image topic's camera height in the IMU frame, where /tf_static says.
  void CameraHeights(RecordingListing& l) {
    std::string imu_frame;
    for (const auto& [id, s] : topics_)
      if (s.type == import::RosType::kImu && !s.frame_id.empty() &&
          (options_.imu_topic.empty() || s.channel->topic == options_.imu_topic)) {
        imu_frame = s.frame_id;
        break;
      }
    if (imu_frame.empty()) return;
    for (const auto& [id, s] : topics_) {
      if (!import::IsImageType(s.type) || s.frame_id.empty()) continue;
      if (const auto x = tf_.StaticLookup(imu_frame, s.frame_id))
        l.camera_height[s.channel->topic] = x->translation().z();
    }
  }

  TopicState* ByTopic(const std::string& topic) {
    for (auto& [id, s] : topics_)
      if (s.channel && s.channel->topic == topic) return &s;
    return nullptr;
  }

  void Write(ImportJobSummary& s);
  void WriteCameras(ImportJobSummary& s);
  void WriteCalibration(ImportJobSummary& s);
  void WriteTfChain(ImportJobSummary& s);
  void ToImuFrame(TopicState& t, const std::string& imu_frame, io::Problems& problems);

  std::string path_, out_;
  const ImportJobOptions& options_;
  std::unique_ptr<import::ImageWriterPool> pool_;
  import::RecordingReport report_;
  std::map<std::uint32_t, TopicState> topics_;
  import::TfTree tf_;
  io::Problems problems_;
};

void Importer::WriteCameras(ImportJobSummary& s) {
  RecordingListing& l = s.recording;
  const fs::path mav0 = fs::path(out_) / "mav0";
  std::vector<io::FrameRecord>* frames[2] = {nullptr, nullptr};
  const std::string* names[2] = {&l.cam0, &l.cam1};
  for (int c = 0; c < 2; ++c) {
    TopicState* t = names[c]->empty() ? nullptr : ByTopic(*names[c]);
    if (!t || t->frames.empty()) continue;
    const fs::path dir = mav0 / ("cam" + std::to_string(c));
    fs::create_directories(mav0);
    fs::rename(t->stage_dir, dir);
    io::WriteFrameCsv((dir / "data.csv").string(),
                      io::FrameIndex((dir / "data").string(), t->frames));
    frames[c] = &t->frames;
    (c == 0 ? s.frames0 : s.frames1) = t->frames.size();
  }
  if (!frames[0] || !frames[1]) return;
  const std::int64_t period = io::MedianFramePeriodNs(io::FrameIndex("", *frames[0]));
  const auto tolerance = static_cast<std::int64_t>(options_.stereo_tolerance * period);
  s.stereo_pairs = PairFrames(*frames[0], *frames[1], tolerance, s.unpaired0, s.unpaired1);
  for (int c = 0; c < 2; ++c) {
    const std::size_t alone = c == 0 ? s.unpaired0 : s.unpaired1;
    if (alone > 0)
      l.problems.Warning(path_ + ": " + *names[c],
                         std::to_string(alone) + " frames have no frame of " + *names[1 - c] +
                             " within " + std::to_string(tolerance / 1e6) +
                             " ms (not a stereo pair)");
  }
}

void Importer::Write(ImportJobSummary& s) {
  RecordingListing& l = s.recording;
  WriteCameras(s);
  if (TopicState* imu = l.imu.empty() ? nullptr : ByTopic(l.imu); imu && !imu->imu.empty()) {
    fs::create_directories(fs::path(out_) / "mav0" / "imu0");
    WriteImuCsv((fs::path(out_) / "mav0" / "imu0" / "data.csv").string(), imu->imu);
    s.imu_rows = imu->imu.size();
  }
  const TopicState* imu = l.imu.empty() ? nullptr : ByTopic(l.imu);
  const std::string imu_frame = imu ? imu->frame_id : "";
  for (auto& [id, t] : topics_) {
    if (t.poses.empty()) continue;
    const std::string file = "trajectories/" + TopicFileName(t.channel->topic) + ".csv";
    fs::create_directories(fs::path(out_) / "trajectories");
    ToImuFrame(t, imu_frame, l.problems);
    const io::Trajectory trajectory(t.poses);
    io::WriteEurocPoses((fs::path(out_) / file).string(), trajectory);
    s.trajectory_files.push_back(file);
    if (t.channel->topic == l.poses) {
      io::WriteEurocPoses((fs::path(out_) / "poses.csv").string(), trajectory);
      s.poses = t.poses.size();
    }
  }
  WriteTfChain(s);
  for (ImportTopic& t : l.topics) {
    const TopicState* state = ByTopic(t.topic);
    if (t.role == "cam0" || t.role == "cam1") t.imported = state->frames.size();
    if (t.role == "imu0") t.imported = state->imu.size();
    if (t.role == "poses" || t.role == "trajectory") t.imported = state->poses.size();
    if (t.role == "tf_static" || t.role == "tf") t.imported = state->transforms;
    if (t.role.rfind("camera_info", 0) == 0) t.imported = state->camera_info ? 1 : 0;
  }
  WriteCalibration(s);
  // Problems found while writing (each topic's overflow count, the calibration).
  l.problems.Append(problems_);
  problems_ = {};
}

// flue's poses are world_from_body with the IMU as the body (the camchain's
// T_cam_imu). A pose topic of another child frame (Odometry's base_link, say)
// is moved onto the IMU by /tf_static: world_from_imu = world_from_child *
// child_from_imu.
void Importer::ToImuFrame(TopicState& t, const std::string& imu_frame, io::Problems& problems) {
  if (t.child_frame.empty() || imu_frame.empty() || t.child_frame == imu_frame) return;
  const std::optional<Eigen::Isometry3d> child_from_imu =
      tf_.StaticLookup(t.child_frame, imu_frame);
  if (!child_from_imu) {
    problems.Warning(path_ + ": " + t.channel->topic,
                     "poses of frame '" + t.child_frame + "', the IMU's is '" + imu_frame +
                         "', and /tf_static does not connect them: taken as the IMU's poses");
    return;
  }
  for (io::StampedPose& p : t.poses) p.world_from_body = p.world_from_body * *child_from_imu;
  problems.Warning(path_ + ": " + t.channel->topic, "poses of frame '" + t.child_frame +
                                                        "' moved onto the IMU's frame '" +
                                                        imu_frame + "' by /tf_static");
}

void Importer::WriteTfChain(ImportJobSummary& s) {
  if (options_.tf_world.empty()) return;
  std::string why;
  const std::vector<io::StampedPose> chain = tf_.Chain(options_.tf_world, options_.tf_body, why);
  if (chain.empty()) {
    s.recording.problems.Error(
        path_, "--tf-world " + options_.tf_world + " --tf-body " + options_.tf_body + ": " + why +
                   "; frames in /tf: " + [&] {
                     std::string all;
                     for (const std::string& f : tf_.Frames()) all += (all.empty() ? "" : ", ") + f;
                     return all.empty() ? std::string("none") : all;
                   }());
    return;
  }
  const std::string file = "trajectories/tf_" + TopicFileName(options_.tf_world) + "_" +
                           TopicFileName(options_.tf_body) + ".csv";
  fs::create_directories(fs::path(out_) / "trajectories");
  const io::Trajectory trajectory(chain);
  io::WriteEurocPoses((fs::path(out_) / file).string(), trajectory);
  io::WriteEurocPoses((fs::path(out_) / "poses.csv").string(), trajectory);
  s.trajectory_files.push_back(file);
  s.tf_trajectory = file;
  s.poses = chain.size();
  s.recording.poses = "/tf " + options_.tf_world + " -> " + options_.tf_body;
}

// camchain.yaml: the user's, or one made from the two cameras' CameraInfo, with
// T_cam_imu from /tf_static (the IMU messages' frame to each camera's) and
// cam1's T_cn_cnm1 from /tf_static or else from the CameraInfos' R and P.
void Importer::WriteCalibration(ImportJobSummary& s) {
  RecordingListing& l = s.recording;
  const fs::path camchain = fs::path(out_) / "camchain.yaml";
  if (!options_.calibration_path.empty()) {
    fs::copy_file(options_.calibration_path, camchain, fs::copy_options::overwrite_existing);
    s.calibration_copied = true;
    s.calibration = "copied from " + options_.calibration_path;
    return;
  }
  if (s.frames0 == 0) return;
  const auto not_written = [&](const std::string& why) {
    l.problems.Warning(out_, "no camchain.yaml: " + why +
                                 "; flue reads a flight with its calibration: import again "
                                 "with --calib camchain.yaml");
  };
  const std::string* cams[2] = {&l.cam0, &l.cam1};
  const std::string* infos[2] = {&l.camera_info0, &l.camera_info1};
  const int count = s.frames1 > 0 ? 2 : 1;
  std::vector<io::CameraCalibration> chain;
  std::string frames[2];
  const TopicState* info_state[2] = {nullptr, nullptr};
  for (int c = 0; c < count; ++c) {
    const TopicState* info = infos[c]->empty() ? nullptr : ByTopic(*infos[c]);
    if (!info || !info->camera_info) {
      not_written("no sensor_msgs/CameraInfo beside " + *cams[c] + " (looked for " +
                  (infos[c]->empty() ? std::string("<namespace>/camera_info") : *infos[c]) + ")");
      return;
    }
    info_state[c] = info;
    io::CameraCalibration cal;
    cal.name = "cam" + std::to_string(c);
    try {
      cal.camera = import::CameraFromInfo(*info->camera_info);
    } catch (const InputError& e) {
      not_written(*infos[c] + " message 0: " + e.what());
      return;
    }
    const TopicState* image = ByTopic(*cams[c]);
    frames[c] = info->camera_info->header.frame_id.empty() ? (image ? image->frame_id : "")
                                                           : info->camera_info->header.frame_id;
    chain.push_back(cal);
  }
  std::string how = "from CameraInfo (" + *infos[0] + (count > 1 ? ", " + *infos[1] : "") + ")";
  const TopicState* imu = l.imu.empty() ? nullptr : ByTopic(l.imu);
  const std::string imu_frame = imu ? imu->frame_id : "";
  for (int c = 0; c < count; ++c) {
    if (imu_frame.empty() || frames[c].empty()) continue;
    if (const auto x = tf_.StaticLookup(frames[c], imu_frame)) {
      chain[c].cam_from_body = *x;
      chain[c].has_cam_from_body = true;
    }
  }
  if (!chain[0].has_cam_from_body)
    l.problems.Warning(out_ + "/camchain.yaml",
                       "no T_cam_imu: /tf_static does not connect the IMU's frame '" + imu_frame +
                           "' and cam0's '" + frames[0] + "'");
  else
    how += ", T_cam_imu from /tf_static";
  if (count > 1) {
    std::optional<Eigen::Isometry3d> cam1_from_cam0;
    if (!frames[0].empty() && !frames[1].empty() && frames[0] != frames[1])
      cam1_from_cam0 = tf_.StaticLookup(frames[1], frames[0]);
    if (cam1_from_cam0) {
      how += ", T_cn_cnm1 from /tf_static";
    } else if ((cam1_from_cam0 = import::StereoFromInfo(*info_state[0]->camera_info,
                                                        *info_state[1]->camera_info))) {
      how += ", T_cn_cnm1 from the CameraInfos' R and P";
    } else {
      not_written("nothing gives cam1 from cam0: /tf_static does not connect '" + frames[0] +
                  "' and '" + frames[1] + "', and " + *infos[1] + "'s P has no baseline");
      return;
    }
    chain[1].cam_from_previous = *cam1_from_cam0;
    if (chain[0].has_cam_from_body && !chain[1].has_cam_from_body) {
      chain[1].cam_from_body = *cam1_from_cam0 * chain[0].cam_from_body;
      chain[1].has_cam_from_body = true;
    }
  }
  io::WriteCamchain(camchain.string(), chain);
  s.calibration = how;
}

}  // namespace

ImportJobSummary RunImportJob(const std::string& recording, const std::string& out_dir,
                              const ImportJobOptions& options) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  if (!options.calibration_path.empty()) io::ReadCamchain(options.calibration_path);
  std::error_code ec;
  if (fs::exists(out_dir) && !fs::is_empty(out_dir, ec))
    throw InputError(out_dir + ": exists and is not empty; import into a new folder");
  const bool created = !fs::exists(out_dir);
  ImportJobSummary s;
  try {
    Importer importer(recording, out_dir, options);
    s = importer.Run();
  } catch (...) {
    if (created) fs::remove_all(out_dir, ec);  // nothing half-written left behind
    throw;
  }
  if (s.frames0 == 0 && s.imu_rows == 0 && s.trajectory_files.empty()) {
    if (created) fs::remove_all(out_dir, ec);
    std::string message = recording + ": nothing usable to import";
    for (std::size_t i = 0; i < s.recording.problems.items().size() && i < 5; ++i)
      message += "\n  " + s.recording.problems.items()[i].ToString();
    throw InputError(message);
  }
  return s;
}

}  // namespace flue::pipeline
