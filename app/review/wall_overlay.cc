#include "app/review/wall_overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace flue::review {
namespace {

// A round step of at least `min` from 1, 2, 5 x 10^k.
double NiceStep(double min) {
  const double base = std::pow(10, std::floor(std::log10(min)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * base >= min) return m * base;
  return 10 * base;
}

}  // namespace

ImU32 SeverityColour(int severity) {
  static const ImU32 colours[] = {IM_COL32(60, 200, 60, 255), IM_COL32(160, 220, 40, 255),
                                  IM_COL32(250, 200, 0, 255), IM_COL32(255, 120, 0, 255),
                                  IM_COL32(255, 30, 30, 255)};
  return colours[std::clamp(severity, 1, 5) - 1];
}

void DrawGrid(ImDrawList* draw, const ReviewSession& s) {
  const io::WallImageGrid& w = s.wall();
  const double px_per_m = s.view.zoom / w.MetresPerPx();
  const Eigen::Vector2d top_left = w.UvAt(s.view.ImageAt({0, 0}));
  const Eigen::Vector2d bottom_right = w.UvAt(s.view.ImageAt(s.view.screen_px));
  const ImU32 line = IM_COL32(255, 255, 255, 70), label = IM_COL32(255, 255, 255, 200);
  // Heights.
  const double dv = NiceStep(90 / px_per_m);
  for (double v = std::ceil(bottom_right.y() / dv) * dv; v <= top_left.y(); v += dv) {
    const double y = s.view.ScreenAt(w.ImageAt({0, v})).y();
    draw->AddLine({0, static_cast<float>(y)},
                  {static_cast<float>(s.view.screen_px.x()), static_cast<float>(y)}, line);
    char text[32];
    std::snprintf(text, sizeof text, "%.*f m", dv < 1 ? 2 : 0, std::abs(v) < 1e-9 ? 0.0 : v);
    draw->AddText({4, static_cast<float>(y) - 14}, label, text);
  }
  // Angles, at the radius of the view's middle height.
  const double v_mid = (top_left.y() + bottom_right.y()) / 2;
  const double r = w.axis.RadiusAt(v_mid);
  const double deg_px = px_per_m * r * M_PI / 180;
  double dt = NiceStep(120 / deg_px);
  if (dt > 90) dt = 90;
  for (double t = std::ceil(top_left.x() / r * 180 / M_PI / dt) * dt;
       t * M_PI / 180 * r <= bottom_right.x(); t += dt) {
    const double x = s.view.ScreenAt(w.ImageAt({t * M_PI / 180 * r, v_mid})).x();
    draw->AddLine({static_cast<float>(x), 0},
                  {static_cast<float>(x), static_cast<float>(s.view.screen_px.y())}, line);
    char text[32];
    std::snprintf(text, sizeof text, "%.0f deg", std::fmod(t, 360.0));
    draw->AddText({static_cast<float>(x) + 3, 22}, label, text);
  }
  // Scale bar.
  const double bar_m = NiceStep(80 / px_per_m);
  const float bar_px = static_cast<float>(bar_m * px_per_m);
  const float y = static_cast<float>(s.view.screen_px.y()) - 40;
  draw->AddRectFilled({16, y - 4}, {16 + bar_px, y + 4}, IM_COL32(255, 255, 255, 230));
  char text[32];
  if (bar_m < 1)
    std::snprintf(text, sizeof text, "%.0f mm", bar_m * 1000);
  else
    std::snprintf(text, sizeof text, "%.0f m", bar_m);
  draw->AddText({16, y - 22}, IM_COL32(255, 255, 255, 255), text);
}

void DrawDefects(ImDrawList* draw, const ReviewSession& s,
                 const std::optional<plan::ReinspectionPlan>& plan) {
  for (const io::DefectRecord& d : s.defects()) {
    const bool selected = s.selected == d.id;
    const ImU32 colour = selected ? kSelectedColour : SeverityColour(d.severity);
    const Eigen::Vector2d c = s.view.ScreenAt(s.DefectImagePx(d));
    if (d.IsBox()) {
      const Eigen::Vector2d half =
          Eigen::Vector2d(d.width_m, d.height_m) / s.wall().MetresPerPx() * s.view.zoom / 2;
      draw->AddRect(Im(c - half), Im(c + half), colour, 0, 0, selected ? 3.f : 2.f);
    }
    draw->AddCircleFilled(Im(c), 5, colour);
    draw->AddCircle(Im(c), 10, colour, 0, selected ? 3.f : 2.f);
    draw->AddText(Im(c + Eigen::Vector2d(12, -7)), colour, std::to_string(d.id).c_str());
  }
  if (plan) {  // the visiting order on the wall
    std::vector<ImVec2> path;
    for (const plan::InspectionPose& p : plan->poses)
      for (const io::DefectRecord& d : s.defects())
        if (d.id == p.defect_id) path.push_back(Im(s.view.ScreenAt(s.DefectImagePx(d))));
    for (std::size_t i = 0; i + 1 < path.size(); ++i)
      draw->AddLine(path[i], path[i + 1], IM_COL32(255, 255, 255, 160), 1.5f);
    for (std::size_t i = 0; i < path.size(); ++i) {
      const std::string label =
          std::string("#").append(std::to_string(i + 1));  // GCC 12 -Wrestrict on "#" + ...
      draw->AddText({path[i].x + 12, path[i].y + 4}, IM_COL32(255, 255, 255, 220), label.c_str());
    }
  }
  if (s.inspected()) {
    const ImVec2 p = Im(s.view.ScreenAt(*s.inspected()));
    draw->AddLine({p.x - 8, p.y}, {p.x + 8, p.y}, kSelectedColour, 2);
    draw->AddLine({p.x, p.y - 8}, {p.x, p.y + 8}, kSelectedColour, 2);
  }
}

void DrawSuggestions(ImDrawList* draw, const ReviewSession& s) {
  const Eigen::AlignedBox2d screen(Eigen::Vector2d(0, 0), s.view.screen_px);
  for (const io::SuggestionRecord& r : s.suggestions()) {
    const Eigen::Vector2d a = s.view.ScreenAt(s.wall().ImageAt({r.u_min_m, r.v_min_m}));
    const Eigen::Vector2d b = s.view.ScreenAt(s.wall().ImageAt({r.u_max_m, r.v_max_m}));
    Eigen::AlignedBox2d box(a.cwiseMin(b), a.cwiseMax(b));
    if (!screen.intersects(box)) continue;
    const bool current = s.suggestion == r.id;
    const ImU32 colour = current ? kCurrentSuggestionColour : kSuggestionColour;
    const float thickness = current ? 3.f : 1.5f;
    std::vector<ImVec2> points;
    for (const auto& p : r.shape_uv)
      points.push_back(Im(s.view.ScreenAt(s.wall().ImageAt({p[0], p[1]}))));
    if (points.size() >= 2)
      draw->AddPolyline(points.data(), static_cast<int>(points.size()), colour,
                        r.polyline ? ImDrawFlags_None : ImDrawFlags_Closed, thickness);
    else
      draw->AddRect(Im(box.min()), Im(box.max()), colour, 0, 0, thickness);
    if (current)  // a frame around it, so a hairline is found at any zoom
      draw->AddRect(Im(box.min() - Eigen::Vector2d(8, 8)), Im(box.max() + Eigen::Vector2d(8, 8)),
                    colour, 0, 0, 1.f);
    const std::string label =
        std::string("s").append(std::to_string(r.id));  // GCC 12 -Wrestrict on "s" + ...
    draw->AddText(Im(Eigen::Vector2d(box.max().x() + 4, box.min().y() - 14)), colour,
                  label.c_str());
  }
}

void Draw3dOverlay(ImDrawList* draw, const ReviewSession& s, const OrbitCamera& orbit,
                   const std::vector<Eigen::Vector3d>& trajectory,
                   const std::optional<plan::ReinspectionPlan>& plan) {
  const Eigen::Vector2d screen = s.view.screen_px;
  const auto at = [&](const Eigen::Vector3d& p) { return orbit.ScreenAt(p, screen); };
  for (std::size_t i = 0; i + 1 < trajectory.size(); ++i) {
    const auto a = at(trajectory[i]), b = at(trajectory[i + 1]);
    if (a && b) draw->AddLine(Im(*a), Im(*b), IM_COL32(120, 180, 255, 140));
  }
  if (plan) {
    const Eigen::Isometry3d world_from_chimney = s.wall().axis.ChimneyFromWorld().inverse();
    std::optional<Eigen::Vector2d> last;
    for (const plan::InspectionPose& p : plan->poses) {
      const auto q = at(world_from_chimney * p.position_m);
      if (q && last) draw->AddLine(Im(*last), Im(*q), IM_COL32(255, 255, 255, 220), 2);
      if (q) draw->AddCircle(Im(*q), 4, IM_COL32(255, 255, 255, 220));
      last = q;
    }
  }
  for (const io::DefectRecord& d : s.defects()) {
    const auto q = at(s.wall().WorldPoint({d.u_m, d.v_m}));
    if (!q) continue;
    const ImU32 colour = s.selected == d.id ? kSelectedColour : SeverityColour(d.severity);
    draw->AddCircleFilled(Im(*q), 5, colour);
    draw->AddCircle(Im(*q), 10, colour, 0, 2);
    draw->AddText(Im(*q + Eigen::Vector2d(12, -7)), colour, std::to_string(d.id).c_str());
  }
}

}  // namespace flue::review
