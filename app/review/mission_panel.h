#pragma once

// flue-review's reinspection mission: its settings, the plan of the defects
// the list shows, the .plan export, the upload to the vehicle on a worker
// thread (the window stays live meanwhile), and the ImGui panel that drives
// them. The script's plan, octagonal, export-plan and upload commands call
// the same methods as the panel's buttons.

#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "app/review/message_log.h"
#include "app/review/review_session.h"
#include "io/project_db.h"
#include "planning/mission_builder.h"
#include "planning/reinspection.h"

namespace flue::review {

// " 3 1 2": the plan's defect ids in visiting order, each after a space (the
// panel's and the script's order line).
std::string VisitingOrder(const plan::ReinspectionPlan& plan);

// What the operator sets in the panel.
struct MissionSettings {
  bool octagonal = false;  // the wall's chimney is an octagon (else round)
  float standoff_m = 1.5f, margin_m = 0.6f, speed_mps = 1.0f, hover_s = 5.0f;
  std::string origin = plan::MissionFrameText().origin;  // LAT,LON,ALT of the floor centre
  bool ardupilot = false;                                // else PX4
  std::string address = "udp:127.0.0.1:14550";           // the vehicle's MAVLink link
};

class MissionPanel {
 public:
  // `log` receives what the panel reports (files written, upload results,
  // its buttons' errors); it must outlive the panel.
  explicit MissionPanel(MessageLog& log) : log_(log) {}
  ~MissionPanel();  // waits for a running upload
  MissionPanel(const MissionPanel&) = delete;
  MissionPanel& operator=(const MissionPanel&) = delete;

  MissionSettings settings;

  // Plans the defects `filter` shows on the wall's chimney
  // (pipeline::ChimneyFromWall, as `flue plan reinspect PROJECT.db` does).
  // flue::InputError for an origin that is not LAT,LON,ALT (the old plan and
  // its options stay) or when the filter shows no defect (then there is no plan).
  void Plan(const ReviewSession& session, const io::DefectFilter& filter);
  const std::optional<plan::ReinspectionPlan>& plan() const { return plan_; }
  // Writes the .plan and its summary into `dir`; returns the .plan's path.
  // flue::InputError before a plan.
  std::string Export(const std::string& dir);
  // Uploads the plan to settings.address on a worker thread; `wait`
  // (scripts) blocks until it is done and throws flue::Error when it failed.
  // flue::InputError before a plan or while an upload runs.
  void Upload(bool wait);

  // The panel's widgets, inside the caller's window.
  void Draw(const ReviewSession& session, const io::DefectFilter& filter);

 private:
  std::string TakeUploadResult();

  MessageLog& log_;
  std::optional<plan::ReinspectionPlan> plan_;
  plan::ReinspectionOptions options_;  // those plan_ was made with
  plan::MissionFrame frame_;
  std::thread upload_;
  std::atomic<bool> uploading_{false};
  std::atomic<double> upload_fraction_{0};
  std::mutex result_mutex_;
  std::string upload_result_;  // set by the upload thread, under result_mutex_
};

}  // namespace flue::review
