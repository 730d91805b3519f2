#pragma once

// What flue-review draws over the wall (ImGui's background draw list): the
// height and angle grid with its scale bar, the defects with the planned
// visiting order, and the same markers projected into the 3D view. Colours
// are shared with the panels (the selection is the same cyan everywhere).

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <imgui.h>

#include "app/review/review_session.h"
#include "planning/reinspection.h"

namespace flue::review {

inline constexpr ImU32 kSelectedColour = IM_COL32(0, 200, 255, 255);
// Open suggestions, and the one under review.
inline constexpr ImU32 kSuggestionColour = IM_COL32(255, 150, 0, 255);
inline constexpr ImU32 kCurrentSuggestionColour = IM_COL32(255, 0, 255, 255);
// Green (1) to red (5); out-of-range severities are clamped.
ImU32 SeverityColour(int severity);

inline ImVec2 Im(const Eigen::Vector2d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y())};
}

// Height lines in metres, angle lines in degrees (at the radius of the
// view's middle height), and a scale bar, at round steps.
void DrawGrid(ImDrawList* draw, const ReviewSession& s);

// Each defect (a box's outline too) with its id; the plan's visiting order as
// a path through its defects; the inspected point as a cross.
void DrawDefects(ImDrawList* draw, const ReviewSession& s,
                 const std::optional<plan::ReinspectionPlan>& plan);

// The open suggestions in view: a crack's centre line, a region's outline
// (its box where the record has no shape), "s" and the id beside it; the one
// under review thicker, in its own colour.
void DrawSuggestions(ImDrawList* draw, const ReviewSession& s);

// In the 3D view: the flight's trajectory (world), the plan's poses and the
// defects, projected by `orbit`.
void Draw3dOverlay(ImDrawList* draw, const ReviewSession& s, const OrbitCamera& orbit,
                   const std::vector<Eigen::Vector3d>& trajectory,
                   const std::optional<plan::ReinspectionPlan>& plan);

}  // namespace flue::review
