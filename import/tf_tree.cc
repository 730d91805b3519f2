#include "import/tf_tree.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <set>

namespace flue::import {

std::optional<Eigen::Isometry3d> ToIsometry(const std::array<double, 3>& t,
                                            const std::array<double, 4>& q_xyzw) {
  const Eigen::Quaterniond q(q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2]);
  const double norm = q.norm();
  if (!(norm > 1e-6) || !std::isfinite(norm)) return std::nullopt;
  for (double v : t)
    if (!std::isfinite(v)) return std::nullopt;
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.linear() = q.normalized().toRotationMatrix();
  x.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  return x;
}

void TfTree::AddStatic(const std::string& parent, const std::string& child,
                       const Eigen::Isometry3d& parent_from_child) {
  static_[{parent, child}] = parent_from_child;
}

bool TfTree::AddDynamic(const std::string& parent, const std::string& child, std::int64_t t_ns,
                        const Eigen::Isometry3d& parent_from_child) {
  std::vector<io::StampedPose>& samples = dynamic_[{parent, child}];
  if (!samples.empty() && t_ns <= samples.back().t_ns) return false;
  samples.push_back({t_ns, parent_from_child});
  return true;
}

bool TfTree::HasFrame(const std::string& frame) const {
  const auto has = [&](const auto& edges) {
    for (const auto& [edge, value] : edges)
      if (edge.first == frame || edge.second == frame) return true;
    return false;
  };
  return has(static_) || has(dynamic_);
}

std::vector<std::string> TfTree::Frames() const {
  std::set<std::string> frames;
  for (const auto& [edge, value] : static_) frames.insert({edge.first, edge.second});
  for (const auto& [edge, value] : dynamic_) frames.insert({edge.first, edge.second});
  return {frames.begin(), frames.end()};
}

std::optional<std::vector<TfTree::Step>> TfTree::Path(const std::string& from,
                                                      const std::string& to,
                                                      bool static_only) const {
  // Breadth first over the frames; each edge may be walked either way.
  std::map<std::string, std::vector<Step>> neighbours;
  const auto add = [&](const Edge& e) {
    neighbours[e.first].push_back({e.first, e.second, true});
    neighbours[e.second].push_back({e.first, e.second, false});
  };
  for (const auto& [edge, value] : static_) add(edge);
  if (!static_only)
    for (const auto& [edge, value] : dynamic_) add(edge);
  if (from == to) return std::vector<Step>{};
  std::map<std::string, Step> came_by;
  std::deque<std::string> queue{from};
  std::set<std::string> seen{from};
  while (!queue.empty()) {
    const std::string frame = queue.front();
    queue.pop_front();
    for (const Step& s : neighbours[frame]) {
      const std::string& next = s.forward ? s.child : s.parent;
      if (!seen.insert(next).second) continue;
      came_by[next] = s;
      if (next == to) {
        std::vector<Step> path;
        for (std::string at = to; at != from;) {
          const Step& step = came_by.at(at);
          path.push_back(step);
          at = step.forward ? step.parent : step.child;
        }
        std::reverse(path.begin(), path.end());
        return path;
      }
      queue.push_back(next);
    }
  }
  return std::nullopt;
}

std::optional<Eigen::Isometry3d> TfTree::StaticLookup(const std::string& target,
                                                      const std::string& source) const {
  // target_from_source = product along the path target -> source of each step's
  // from_next: walking parent -> child multiplies parent_from_child.
  const auto path = Path(target, source, true);
  if (!path) return std::nullopt;
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  for (const Step& s : *path) {
    const Eigen::Isometry3d& e = static_.at({s.parent, s.child});
    x = x * (s.forward ? e : e.inverse());
  }
  return x;
}

std::vector<io::StampedPose> TfTree::Chain(const std::string& world, const std::string& body,
                                           std::string& why) const {
  if (!HasFrame(world) || !HasFrame(body)) {
    why = "no transform names frame '" + (HasFrame(world) ? body : world) + "'";
    return {};
  }
  const auto path = Path(world, body, false);
  if (!path) {
    why = "frames '" + world + "' and '" + body + "' are not connected by /tf or /tf_static";
    return {};
  }
  // The busiest dynamic edge on the path gives the stamps.
  const std::vector<io::StampedPose>* driver = nullptr;
  std::map<Edge, io::Trajectory> dynamic;
  for (const Step& s : *path) {
    const auto it = dynamic_.find({s.parent, s.child});
    if (it == dynamic_.end()) continue;
    dynamic.emplace(it->first, io::Trajectory(it->second));
    if (!driver || it->second.size() > driver->size()) driver = &it->second;
  }
  if (!driver) {
    why = "only static transforms lie between '" + world + "' and '" + body + "'";
    return {};
  }
  constexpr std::int64_t kMaxGapNs = 1'000'000'000;
  std::vector<io::StampedPose> out;
  out.reserve(driver->size());
  for (const io::StampedPose& sample : *driver) {
    Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
    bool ok = true;
    for (const Step& s : *path) {
      const Edge edge{s.parent, s.child};
      Eigen::Isometry3d e;
      if (const auto d = dynamic.find(edge); d != dynamic.end()) {
        const io::PoseSample at = d->second.At(sample.t_ns, kMaxGapNs);
        if (at.status != io::PoseLookup::kOk) {
          ok = false;
          break;
        }
        e = at.world_from_body;
      } else {
        e = static_.at(edge);
      }
      x = x * (s.forward ? e : e.inverse());
    }
    if (ok) out.push_back({sample.t_ns, x});
  }
  if (out.empty()) why = "the dynamic transforms between '" + world + "' and '" + body +
                         "' never overlap in time";
  return out;
}

}  // namespace flue::import
