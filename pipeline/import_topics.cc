// The listing half of `flue import`: topics, their statistics and roles.

#include <algorithm>
#include <cmath>
#include <map>

#include "import/recording.h"
#include "import/ros_messages.h"
#include "import/tf_tree.h"
#include "io/error.h"
#include "pipeline/import_job.h"

namespace flue::pipeline {

std::string ImportJobOptions::Check() const {
  if (!(stereo_tolerance > 0 && stereo_tolerance <= 0.5))
    return "stereo tolerance " + std::to_string(stereo_tolerance) + " is outside (0, 0.5]";
  if (png_compression < 0 || png_compression > 9)
    return "PNG compression " + std::to_string(png_compression) + " is outside 0..9";
  if (encoder_threads < 0) return "encoder threads must be 0 (one per core) or more";
  if (!cam1_topic.empty() && cam1_topic == cam0_topic)
    return "cam0 and cam1 are both " + cam0_topic;
  if (tf_world.empty() != tf_body.empty())
    return "give both --tf-world and --tf-body (the /tf chain world_from_body), or neither";
  if (!tf_world.empty() && tf_world == tf_body)
    return "--tf-world and --tf-body are both " + tf_world;
  if (!tf_world.empty() && !poses_topic.empty())
    return "--poses and --tf-world/--tf-body both choose poses.csv; give one";
  return "";
}

std::string TopicFileName(const std::string& topic) {
  std::string name;
  for (char c : topic) {
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.';
    if (keep)
      name += c;
    else if (!name.empty() && name.back() != '_')
      name += '_';
  }
  while (!name.empty() && name.back() == '_') name.pop_back();
  return name.empty() ? "topic" : name;
}

bool IsStaticTf(const std::string& topic) {
  return topic.size() >= 9 && topic.compare(topic.size() - 9, 9, "tf_static") == 0;
}

namespace {

// The camera's namespace: "/cam0/image_raw" and "/cam0/image_raw/compressed" -> "/cam0".
std::string CameraNamespace(std::string topic) {
  for (const char* suffix :
       {"/compressed", "/image_raw", "/image_rect", "/image_color", "/image_mono", "/image"}) {
    const std::string s = suffix;
    if (topic.size() > s.size() && topic.compare(topic.size() - s.size(), s.size(), s) == 0)
      topic.erase(topic.size() - s.size());
  }
  return topic;
}

std::string CameraInfoTopic(const RecordingListing& listing, const std::string& image_topic) {
  if (image_topic.empty()) return "";
  const std::string wanted = CameraNamespace(image_topic) + "/camera_info";
  for (const ImportTopic& t : listing.topics)
    if (t.topic == wanted && import::RosTypeOf(t.type) == import::RosType::kCameraInfo &&
        t.messages > 0)
      return t.topic;
  return "";
}

ImportTopic* Find(RecordingListing& listing, const std::string& topic) {
  for (ImportTopic& t : listing.topics)
    if (t.topic == topic) return &t;
  return nullptr;
}

// A topic the user named: it must exist and be of a kind that fits the role.
void Named(RecordingListing& listing, const std::string& topic, const char* flag,
           bool (*fits)(import::RosType), std::string& chosen) {
  if (topic.empty()) return;
  const ImportTopic* t = Find(listing, topic);
  if (!t) throw InputError(listing.path + ": " + flag + " " + topic + ": no such topic");
  if (!fits(import::RosTypeOf(t->type)))
    throw InputError(listing.path + ": " + flag + " " + topic + " is a " + t->type +
                     ", not a type flue imports for that role");
  chosen = topic;
}

bool Close(double a, double b) { return std::abs(a - b) <= 0.05 * std::max(a, b); }

void ChooseStereo(RecordingListing& listing) {
  std::vector<const ImportTopic*> images;
  for (const ImportTopic& t : listing.topics)
    if (import::IsImageType(import::RosTypeOf(t.type)) && t.messages > 0 &&
        t.topic != listing.cam0 && t.topic != listing.cam1)
      images.push_back(&t);
  if (!listing.cam0.empty() && listing.cam1.empty()) {
    const ImportTopic* cam0 = Find(listing, listing.cam0);
    for (const ImportTopic* t : images)
      if (t->type == cam0->type && Close(t->rate_hz, cam0->rate_hz)) {
        listing.cam1 = t->topic;
        return;
      }
    return;
  }
  if (!listing.cam0.empty()) return;
  for (std::size_t i = 0; i < images.size(); ++i)
    for (std::size_t j = i + 1; j < images.size(); ++j)
      if (images[i]->type == images[j]->type && Close(images[i]->rate_hz, images[j]->rate_hz)) {
        listing.cam0 = images[i]->topic;
        if (listing.cam1.empty()) listing.cam1 = images[j]->topic;
        // cam0 is the upper camera: by /tf_static's heights in the IMU frame (z up,
        // REP 103) where it gives both and they differ; else in name order.
        const auto h0 = listing.camera_height.find(listing.cam0);
        const auto h1 = listing.camera_height.find(listing.cam1);
        if (h0 != listing.camera_height.end() && h1 != listing.camera_height.end() &&
            h1->second > h0->second + 0.01) {
          std::swap(listing.cam0, listing.cam1);
          listing.problems.Warning(listing.path, "cam0 is " + listing.cam0 +
                                                     ", the upper camera by /tf_static (" +
                                                     std::to_string(h1->second - h0->second) +
                                                     " m above " + listing.cam1 + ")");
        }
        return;
      }
  if (!images.empty()) listing.cam0 = images.front()->topic;  // a single camera
}

}  // namespace

void ChooseTopics(const ImportJobOptions& options, RecordingListing& listing) {
  std::sort(listing.topics.begin(), listing.topics.end(),
            [](const ImportTopic& a, const ImportTopic& b) { return a.topic < b.topic; });
  Named(listing, options.cam0_topic, "--cam0", import::IsImageType, listing.cam0);
  Named(listing, options.cam1_topic, "--cam1", import::IsImageType, listing.cam1);
  Named(
      listing, options.imu_topic, "--imu",
      [](import::RosType t) { return t == import::RosType::kImu; }, listing.imu);
  Named(listing, options.poses_topic, "--poses", import::IsPoseType, listing.poses);
  ChooseStereo(listing);
  const bool tf_chain = !options.tf_world.empty();
  for (ImportTopic& t : listing.topics) {
    const import::RosType type = import::RosTypeOf(t.type);
    if (t.messages == 0 || !import::IsKnownEncoding(t.encoding)) continue;
    if (listing.imu.empty() && type == import::RosType::kImu) listing.imu = t.topic;
    if (listing.poses.empty() && !tf_chain && import::IsPoseType(type)) listing.poses = t.topic;
  }
  listing.camera_info0 = CameraInfoTopic(listing, listing.cam0);
  listing.camera_info1 = CameraInfoTopic(listing, listing.cam1);
  for (ImportTopic& t : listing.topics) {
    const import::RosType type = import::RosTypeOf(t.type);
    if (!import::IsKnownEncoding(t.encoding))
      t.role = "not imported: message encoding '" + t.encoding + "' is not cdr or ros1";
    else if (t.topic == listing.cam0)
      t.role = "cam0";
    else if (t.topic == listing.cam1)
      t.role = "cam1";
    else if (!listing.cam0.empty() && t.topic == listing.camera_info0)
      t.role = "camera_info cam0";
    else if (!listing.cam1.empty() && t.topic == listing.camera_info1)
      t.role = "camera_info cam1";
    else if (type == import::RosType::kCameraInfo)
      t.role = "not imported: a CameraInfo beside no chosen camera";
    else if (type == import::RosType::kTfMessage)
      t.role = IsStaticTf(t.topic) ? "tf_static" : "tf";
    else if (t.topic == listing.imu)
      t.role = "imu0";
    else if (t.topic == listing.poses)
      t.role = "poses";
    else if (import::IsPoseType(type))
      t.role = "trajectory";
    else if (import::IsImageType(type))
      t.role = "not imported: an image topic besides cam0 and cam1";
    else if (type == import::RosType::kImu)
      t.role = "not imported: a second IMU";
    else
      t.role = "not imported: type " + (t.type.empty() ? std::string("(no schema)") : t.type) +
               " is not one flue reads";
  }
}

void DescribeRecording(const import::RecordingReport& report, RecordingListing& listing) {
  listing.format = report.format;
  listing.has_summary = report.indexed;
  listing.bytes = report.file_bytes;
  listing.profile = report.profile;
  listing.library = report.library;
  listing.cut_at = report.cut_at;
  listing.problems.Append(report.problems);
}

RecordingListing ListRecording(const std::string& path, const ImportJobOptions& options) {
  if (const std::string error = options.Check(); !error.empty()) throw InputError(error);
  RecordingListing listing;
  listing.path = path;
  std::map<std::uint32_t, ImportTopic> topics;
  import::RecordingReadOptions read;
  read.check_crc = options.check_crc;
  read.progress = options.progress;
  // Payloads are not decoded, except what orders the stereo pair as the import
  // does: the first header of each image and IMU topic (its frame) and /tf_static.
  std::map<std::string, std::string> frames;  // topic -> frame_id
  std::string imu_frame;
  import::TfTree tf;
  import::RecordingReport report =
      import::ReadRecording(path, read, [&](const import::RecordedMessage& m) {
        ImportTopic& t = topics[m.channel->id];
  const bool first = t.messages++ == 0;
  if (first) t.first_ns = m.log_time_ns;
  t.first_ns = std::min(t.first_ns, m.log_time_ns);
  t.last_ns = std::max(t.last_ns, m.log_time_ns);
  const import::RosType type = import::RosTypeOf(m.channel->schema_name);
  const bool wanted = (first && (import::IsImageType(type) || type == import::RosType::kImu)) ||
                      (type == import::RosType::kTfMessage && IsStaticTf(m.channel->topic));
  if (!wanted || !import::IsKnownEncoding(m.channel->message_encoding)) return;
  try {
    const import::RosMessage msg = import::DecodeMessage(type, m.channel->message_encoding, m.data);
    if (type == import::RosType::kTfMessage) {
      for (const import::RosPose& x : msg.tf.transforms)
        if (const auto e = import::ToIsometry(x.position, x.orientation_xyzw))
          tf.AddStatic(x.header.frame_id, x.child_frame_id, *e);
    } else if (type == import::RosType::kImu) {
      if (imu_frame.empty() && (options.imu_topic.empty() || options.imu_topic == m.channel->topic))
        imu_frame = msg.header().frame_id;
    } else {
      frames[m.channel->topic] = msg.header().frame_id;
    }
  } catch (const InputError&) {
    // The import names bad messages; the listing only counts them.
  }
});
if (!imu_frame.empty())
  for (const auto& [topic, frame] : frames)
    if (const auto x = tf.StaticLookup(imu_frame, frame))
      listing.camera_height[topic] = x->translation().z();
for (const auto& [id, channel] : report.channels) {
  ImportTopic t = topics[id];
  t.topic = channel.topic;
  t.type = channel.schema_name;
  t.encoding = channel.message_encoding;
  if (t.messages > 1 && t.last_ns > t.first_ns)
    t.rate_hz = (t.messages - 1) * 1e9 / static_cast<double>(t.last_ns - t.first_ns);
  listing.topics.push_back(t);
}
DescribeRecording(report, listing);
for (const ImportTopic& t : listing.topics) {
  if (t.messages == 0) continue;
  if (listing.start_ns == 0 || t.first_ns < listing.start_ns) listing.start_ns = t.first_ns;
  listing.end_ns = std::max(listing.end_ns, t.last_ns);
}
ChooseTopics(options, listing);
return listing;
}  // namespace flue::pipeline

nlohmann::json ToJson(const RecordingListing& listing) {
  nlohmann::json topics = nlohmann::json::array();
  for (const ImportTopic& t : listing.topics)
    topics.push_back({{"topic", t.topic},
                      {"type", t.type},
                      {"encoding", t.encoding},
                      {"messages", t.messages},
                      {"imported", t.imported},
                      {"skipped", t.skipped},
                      {"rate_hz", t.rate_hz},
                      {"first_ns", t.first_ns},
                      {"last_ns", t.last_ns},
                      {"role", t.role}});
  nlohmann::json problems = nlohmann::json::array();
  for (const io::Problem& p : listing.problems.items())
    problems.push_back({{"severity", p.severity == io::Severity::kError ? "error" : "warning"},
                        {"place", p.place},
                        {"message", p.message}});
  return {{"path", listing.path},
          {"format", listing.format},
          {"bytes", listing.bytes},
          {"profile", listing.profile},
          {"library", listing.library},
          {"has_summary", listing.has_summary},
          {"start_ns", listing.start_ns},
          {"end_ns", listing.end_ns},
          {"duration_s", (listing.end_ns - listing.start_ns) * 1e-9},
          {"cam0", listing.cam0},
          {"cam1", listing.cam1},
          {"imu", listing.imu},
          {"poses", listing.poses},
          {"camera_info", {listing.camera_info0, listing.camera_info1}},
          {"cut_at", listing.cut_at ? nlohmann::json(*listing.cut_at) : nlohmann::json(nullptr)},
          {"topics", topics},
          {"problems", problems}};
}

nlohmann::json ToJson(const ImportJobSummary& s) {
  return {{"recording", ToJson(s.recording)},
          {"out", s.out_dir},
          {"frames", {s.frames0, s.frames1}},
          {"stereo_pairs", s.stereo_pairs},
          {"unpaired", {s.unpaired0, s.unpaired1}},
          {"imu_rows", s.imu_rows},
          {"trajectories", s.trajectory_files},
          {"poses", s.poses},
          {"calibration_copied", s.calibration_copied},
          {"calibration", s.calibration},
          {"tf_trajectory", s.tf_trajectory},
          {"seconds", s.seconds},
          {"mb_per_s", s.mb_per_s}};
}

}  // namespace flue::pipeline
