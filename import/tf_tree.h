#pragma once

// The transforms of /tf_static and /tf (tf2_msgs/TFMessage, or lone
// TransformStamped messages) as a tree of frames: each TransformStamped says
// parent_from_child (header.frame_id is the parent). Static edges give the
// sensor extrinsics; dynamic edges, composed along the path between two frames
// and interpolated at the stamps of the busiest dynamic edge on it, give a
// world_from_body trajectory. No extrapolation: a stamp outside a dynamic
// edge's samples (or in a gap longer than a second) is left out.

#include <array>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "io/trajectory.h"

namespace flue::import {

class TfTree {
 public:
  // A static transform; a later one for the same edge replaces it.
  void AddStatic(const std::string& parent, const std::string& child,
                 const Eigen::Isometry3d& parent_from_child);
  // A dynamic sample; stamps of an edge must increase (false, not kept, otherwise).
  bool AddDynamic(const std::string& parent, const std::string& child, std::int64_t t_ns,
                  const Eigen::Isometry3d& parent_from_child);

  bool HasFrame(const std::string& frame) const;
  std::vector<std::string> Frames() const;  // sorted
  std::size_t static_edges() const { return static_.size(); }
  std::size_t dynamic_edges() const { return dynamic_.size(); }

  // target_from_source through static edges alone; nullopt when they do not connect.
  std::optional<Eigen::Isometry3d> StaticLookup(const std::string& target,
                                                const std::string& source) const;

  // world_from_body over time; empty with `why` set when the frames do not
  // connect or no dynamic edge lies between them.
  std::vector<io::StampedPose> Chain(const std::string& world, const std::string& body,
                                     std::string& why) const;

 private:
  struct Step {
    std::string parent, child;
    bool forward;  // walking parent -> child (true) or child -> parent
  };
  // The edges from `from` to `to`, static or dynamic; nullopt when not connected.
  std::optional<std::vector<Step>> Path(const std::string& from, const std::string& to,
                                        bool static_only) const;

  using Edge = std::pair<std::string, std::string>;  // (parent, child)
  std::map<Edge, Eigen::Isometry3d> static_;
  std::map<Edge, std::vector<io::StampedPose>> dynamic_;
};

// parent_from_child of a transform's translation and rotation (x, y, z, w);
// nullopt for a zero or non-finite quaternion or translation.
std::optional<Eigen::Isometry3d> ToIsometry(const std::array<double, 3>& t,
                                            const std::array<double, 4>& q_xyzw);

}  // namespace flue::import
