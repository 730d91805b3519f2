#include "app/review/mission_panel.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "io/error.h"
#include "io/mission_upload.h"
#include "pipeline/mission_files.h"
#include "pipeline/project.h"

namespace flue::review {
namespace {

// The defects the list shows (its filter), as planning targets.
std::vector<io::DefectRecord> Shown(const ReviewSession& s, const io::DefectFilter& filter) {
  std::vector<io::DefectRecord> out;
  for (const io::DefectRecord& d : s.defects())
    if (filter.Matches(d)) out.push_back(d);
  return out;
}

}  // namespace

std::string VisitingOrder(const plan::ReinspectionPlan& plan) {
  std::string order;
  for (const plan::InspectionPose& p : plan.poses)  // not `" " + ...`: GCC 12 -Wrestrict
    order.append(" ").append(std::to_string(p.defect_id));
  return order;
}

MissionPanel::~MissionPanel() {
  if (upload_.joinable()) upload_.join();
}

void MissionPanel::Plan(const ReviewSession& s, const io::DefectFilter& filter) {
  const MissionSettings& m = settings;
  plan::MissionFrame frame = frame_;
  plan::MissionFrameText place;
  place.origin = m.origin;
  place.autopilot = m.ardupilot ? "ardupilot" : "px4";
  place.ApplyTo(frame);  // first: a bad origin leaves the old plan as it was
  plan::ReinspectionOptions o = options_;
  o.chimney = pipeline::ChimneyFromWall(
      s.wall(), m.octagonal ? io::ChimneySection::kOctagonal : io::ChimneySection::kRound);
  o.standoff_m = m.standoff_m;
  o.safety_margin_m = m.margin_m;
  o.speed_mps = m.speed_mps;
  o.hover_s = m.hover_s;
  frame_ = frame;
  options_ = o;
  plan_.reset();
  const std::vector<io::DefectRecord> shown = Shown(s, filter);
  if (shown.empty()) throw InputError("no defects to plan (the list's filter shows none)");
  plan_ = plan::PlanReinspection(pipeline::DefectTargets(s.wall(), shown), o);
}

std::string MissionPanel::Export(const std::string& dir) {
  if (!plan_) throw InputError("plan the mission first");
  const pipeline::ReinspectionFiles f = pipeline::WriteReinspection(dir, *plan_, options_, frame_);
  log_.Add("wrote " + f.plan + " and " + f.summary);
  return f.plan;
}

void MissionPanel::Upload(bool wait) {
  if (!plan_) throw InputError("plan the mission first");
  if (uploading_) throw InputError("an upload is running");
  if (upload_.joinable()) upload_.join();
  const io::Mission mission = plan::ReinspectionMission(*plan_, options_, frame_);
  uploading_ = true;
  upload_fraction_ = 0;
  upload_ = std::thread([this, mission, address = settings.address] {
    std::string result;
    try {
      io::UploadOptions u;
      u.timeout = std::chrono::milliseconds(500);
      u.retries = 3;
      u.progress = [this](const Progress& p) {
        if (p.total > 0)
          upload_fraction_ = static_cast<double>(p.done) / static_cast<double>(p.total);
        return true;
      };
      const auto link = io::OpenMavlinkLink(address);
      const io::UploadSummary sum = io::UploadMission(mission, *link, u);
      char text[160];
      std::snprintf(text, sizeof text, "uploaded %zu items to %s in %.2f s (accepted)", sum.items,
                    address.c_str(), sum.seconds);
      result = text;
    } catch (const std::exception& e) {  // the worker's boundary: one line for the window
      result = e.what();
      if (result.rfind("upload", 0) != 0) result = "upload failed: " + result;
    }
    std::lock_guard<std::mutex> lock(result_mutex_);
    upload_result_ = result;
    uploading_ = false;
  });
  if (wait) {
    upload_.join();
    const std::string result = TakeUploadResult();
    log_.Add(result);
    if (result.rfind("uploaded ", 0) != 0) throw Error(result);
  }
}

std::string MissionPanel::TakeUploadResult() {
  std::lock_guard<std::mutex> lock(result_mutex_);
  std::string r;
  std::swap(r, upload_result_);
  return r;
}

void MissionPanel::Draw(const ReviewSession& s, const io::DefectFilter& filter) {
  MissionSettings& m = settings;
  ImGui::TextWrapped("Plans the defects the list shows.");
  ImGui::Checkbox("octagonal section", &m.octagonal);
  ImGui::SliderFloat("standoff m", &m.standoff_m, 0.5f, 3.0f);
  ImGui::SliderFloat("margin m", &m.margin_m, 0.2f, 1.5f);
  ImGui::SliderFloat("speed m/s", &m.speed_mps, 0.2f, 3.0f);
  ImGui::SliderFloat("hover s", &m.hover_s, 0.0f, 30.0f);
  ImGui::InputText("origin", &m.origin);
  ImGui::Checkbox("ArduPilot (else PX4)", &m.ardupilot);
  if (ImGui::Button("Plan")) log_.Guarded([&] { Plan(s, filter); });
  if (plan_) {
    ImGui::TextWrapped("order:%s; %.1f s of flight (%s%s)", VisitingOrder(*plan_).c_str(),
                       plan_->flight_time_s, plan_->method.c_str(),
                       plan_->optimal ? ", optimal" : "");
    if (ImGui::Button("Export .plan"))
      log_.Guarded([&] {
        Export((std::filesystem::path(s.project_path()).parent_path() / "reinspection").string());
      });
    ImGui::InputText("vehicle", &m.address);
    if (uploading_) {
      ImGui::ProgressBar(static_cast<float>(upload_fraction_.load()));
    } else if (ImGui::Button("Upload")) {
      log_.Guarded([&] { Upload(false); });
    }
  }
  if (!uploading_) {  // a finished upload's result, once
    const std::string result = TakeUploadResult();
    if (!result.empty()) log_.Add(result);
  }
}

}  // namespace flue::review
