#include "reconstruction/bundle_adjustment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "io/error.h"
#include "io/stopwatch.h"
#include "reconstruction/reprojection_cost.h"

namespace flue::recon {
namespace {

// Intrinsics block: fx, fy, cx, cy, then the model's four coefficients.
constexpr int kIntrinsics = ReprojectionCost::kIntrinsics;
// Fewer tracks than this in a trial: the intrinsics pass runs on all of them.
constexpr std::size_t kMinTrialTracks = 2000;

// The onboard estimate's motion between two keyframes, as a soft constraint.
struct RelativeMotion {
  RelativeMotion(const Eigen::Isometry3d& b_from_a, double sigma_t, double sigma_r)
      : rotation(b_from_a.linear()),
        translation(b_from_a.translation()),
        sigma_t(sigma_t),
        sigma_r(sigma_r) {}

  template <typename T>
  bool operator()(const T* qa, const T* ta, const T* qb, const T* tb, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> ra(qa), rb(qb);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pa(ta), pb(tb);
    // b_from_a = cam0_from_world_b * world_from_cam0_a.
    const Eigen::Quaternion<T> r = rb * ra.conjugate();
    const Eigen::Matrix<T, 3, 1> t = pb - r * pa;
    const Eigen::Quaternion<T> error = rotation.cast<T>().conjugate() * r;
    const T sign = error.w() < T(0) ? T(-1) : T(1);
    for (int i = 0; i < 3; ++i) {
      residual[i] = sign * T(2) * error.vec()[i] / T(sigma_r);
      residual[3 + i] = (t[i] - T(translation[i])) / T(sigma_t);
    }
    return true;
  }

  Eigen::Quaterniond rotation;
  Eigen::Vector3d translation;
  double sigma_t, sigma_r;
};

std::array<double, kIntrinsics> ToBlock(const io::Camera& c) {
  std::array<double, kIntrinsics> b{};
  b[0] = c.intrinsics().fx;
  b[1] = c.intrinsics().fy;
  b[2] = c.intrinsics().cx;
  b[3] = c.intrinsics().cy;
  for (std::size_t i = 0; i < c.coeffs().size() && i < 4; ++i) b[4 + i] = c.coeffs()[i];
  return b;
}

io::Camera FromBlock(const io::Camera& c, const std::array<double, kIntrinsics>& b) {
  std::vector<double> coeffs(c.coeffs().size());
  for (std::size_t i = 0; i < coeffs.size(); ++i) coeffs[i] = b[4 + i];
  return io::Camera(c.width(), c.height(), {b[0], b[1], b[2], b[3]}, c.model(), coeffs);
}

struct ObservationRef {
  std::size_t track = 0;
  int keyframe = 0;
  int camera = 0;
  Eigen::Vector2d pixel;
};

class ProgressForwarder : public ceres::IterationCallback {
 public:
  ProgressForwarder(const ProgressCallback& progress, int max) : progress_(progress), max_(max) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (!progress_) return ceres::SOLVER_CONTINUE;
    const bool go_on = progress_({"bundle adjustment", static_cast<std::size_t>(s.iteration),
                                  static_cast<std::size_t>(max_)});
    cancelled_ = cancelled_ || !go_on;
    return go_on ? ceres::SOLVER_CONTINUE : ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }
  bool cancelled() const { return cancelled_; }

 private:
  const ProgressCallback& progress_;
  int max_;
  bool cancelled_ = false;
};

}  // namespace

std::string BundleOptions::Check() const {
  if (!(loss_px > 0)) return "loss scale must be positive";
  if (!(outlier_px > 0)) return "outlier threshold must be positive";
  if (!(prior_translation_m >= 0 && prior_rotation_deg >= 0))
    return "prior sigmas must not be negative";
  if (max_iterations < 1) return "at least one iteration";
  if (threads < 1) return "at least one thread";
  if (!(intrinsics_trial_fraction > 0 && intrinsics_trial_fraction <= 1))
    return "the intrinsics trial's share of the tracks is a fraction in (0, 1]";
  if (!(min_intrinsics_gain >= 0 && min_intrinsics_gain < 1))
    return "the intrinsics pass's required gain is a fraction in [0, 1)";
  return {};
}

BundleSummary AdjustBundle(std::vector<Keyframe>& keyframes, const TrackSet& tracks,
                           io::StereoRig& rig, std::vector<Eigen::Vector3d>& points,
                           const BundleOptions& o, const BundleImu* imu) {
  if (const std::string error = o.Check(); !error.empty()) throw InputError(error);
  if (keyframes.size() < 2 || tracks.tracks.empty())
    throw InputError("bundle adjustment needs at least two linked keyframes");
  const std::size_t n = keyframes.size();
  if (imu && imu->t_imu_ns.size() != n)
    throw InputError("bundle adjustment: IMU times for " + std::to_string(imu->t_imu_ns.size()) +
                     " keyframes, " + std::to_string(n) + " keyframes");
  std::optional<InertialState> inertial;
  if (imu) inertial = StartInertialState(*imu);
  std::optional<InertialState> saved_inertial;
  std::vector<Eigen::Quaterniond> rotation(n);
  std::vector<Eigen::Vector3d> translation(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Isometry3d cam0_from_world = keyframes[k].world_from_cam0.inverse();
    rotation[k] = Eigen::Quaterniond(cam0_from_world.linear()).normalized();
    translation[k] = cam0_from_world.translation();
  }
  // Each track's point starts at the mean of its stereo points under the prior.
  points.assign(tracks.tracks.size(), Eigen::Vector3d::Zero());
  std::vector<ObservationRef> observations;
  for (std::size_t t = 0; t < tracks.tracks.size(); ++t) {
    const Track& track = tracks.tracks[t];
    const Keyframe& source = keyframes[static_cast<std::size_t>(track.keyframe)];
    points[t] = source.world_from_cam0 *
                source.features.point_cam0[static_cast<std::size_t>(track.feature)];
    for (const Observation& ob : track.observations)
      observations.push_back({t, ob.keyframe, ob.camera, ob.pixel});
  }
  std::array<std::array<double, kIntrinsics>, 2> intrinsics = {ToBlock(rig.cam0),
                                                               ToBlock(rig.cam1)};
  const io::Camera* cameras[2] = {&rig.cam0, &rig.cam1};
  const Eigen::Isometry3d cam_from_cam0[2] = {Eigen::Isometry3d::Identity(), rig.cam1_from_cam0};

  BundleSummary summary;
  summary.points = points.size();
  std::vector<bool> active(observations.size(), true);
  // Stages: 0 points alone (the stereo starts are noisy), 1 poses and points,
  // 2 intrinsics too on a subset of the tracks (the trial), 3 intrinsics on all.
  // A calibration that is right gains nothing from the intrinsics (the usual
  // case, and then the pass is undone): the trial finds that out at a fraction
  // of the cost, and only a trial that gains is followed by the full pass.
  const std::size_t trial_stride =
      o.intrinsics_trial_fraction < 1
          ? static_cast<std::size_t>(std::lround(1 / o.intrinsics_trial_fraction))
          : 1;
  const bool trial = trial_stride > 1 && tracks.tracks.size() / trial_stride >= kMinTrialTracks;
  std::vector<int> stages = {0, 1};
  if (o.refine_intrinsics) stages.push_back(trial ? 2 : 3);
  decltype(rotation) saved_rotation;  // the state before the intrinsics pass
  decltype(translation) saved_translation;
  std::vector<Eigen::Vector3d> saved_points;
  decltype(intrinsics) saved_intrinsics;
  for (std::size_t stage_index = 0; stage_index < stages.size(); ++stage_index) {
    const int stage = stages[stage_index];
    const bool refine_intrinsics = stage >= 2;
    const auto start = std::chrono::steady_clock::now();
    ceres::Problem::Options problem_options;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    ceres::EigenQuaternionManifold quaternion;
    ceres::SubsetManifold focal_and_centre_only(kIntrinsics, {4, 5, 6, 7});  // no distortion
    std::vector<ceres::ResidualBlockId> blocks;
    std::vector<std::size_t> block_observation;
    for (std::size_t i = 0; i < observations.size(); ++i) {
      if (!active[i]) continue;
      const ObservationRef& ob = observations[i];
      if (stage == 2 && ob.track % trial_stride != 0) continue;
      const int c = ob.camera;
      const auto k = static_cast<std::size_t>(ob.keyframe);
      auto& camera_block = intrinsics[static_cast<std::size_t>(c)];
      const auto moves = stage == 0          ? ReprojectionCost::Moves::kPoint
                         : refine_intrinsics ? ReprojectionCost::Moves::kAll
                                             : ReprojectionCost::Moves::kPosePoint;
      auto* cost = new ReprojectionCost(moves, ob.pixel, cameras[c]->model(), cam_from_cam0[c],
                                        camera_block, rotation[k].normalized(), translation[k]);
      auto* loss = new ceres::CauchyLoss(o.loss_px);
      if (moves == ReprojectionCost::Moves::kPoint) {
        blocks.push_back(problem.AddResidualBlock(cost, loss, points[ob.track].data()));
      } else if (moves == ReprojectionCost::Moves::kPosePoint) {
        blocks.push_back(problem.AddResidualBlock(cost, loss, rotation[k].coeffs().data(),
                                                  translation[k].data(), points[ob.track].data()));
      } else {
        blocks.push_back(problem.AddResidualBlock(cost, loss, rotation[k].coeffs().data(),
                                                  translation[k].data(), points[ob.track].data(),
                                                  camera_block.data()));
      }
      block_observation.push_back(i);
    }
    if (inertial && stage > 0) {
      AddInertialFactors(problem, *imu, *inertial, rotation, translation);
      summary.imu_factors = inertial->preintegrations.size();
    } else if (!inertial && o.prior_translation_m > 0 && o.prior_rotation_deg > 0) {
      for (std::size_t k = 1; k < n; ++k) {
        const Eigen::Isometry3d b_from_a =
            keyframes[k].prior_world_from_cam0.inverse() * keyframes[k - 1].prior_world_from_cam0;
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<RelativeMotion, 6, 4, 3, 4, 3>(new RelativeMotion(
                b_from_a, o.prior_translation_m, o.prior_rotation_deg * M_PI / 180)),
            nullptr, rotation[k - 1].coeffs().data(), translation[k - 1].data(),
            rotation[k].coeffs().data(), translation[k].data());
      }
    }
    for (std::size_t k = 0; k < n; ++k)
      if (problem.HasParameterBlock(rotation[k].coeffs().data()))
        problem.SetManifold(rotation[k].coeffs().data(), &quaternion);
    if (stage == 0)
      for (std::size_t k = 0; k < n; ++k)
        if (problem.HasParameterBlock(rotation[k].coeffs().data())) {
          problem.SetParameterBlockConstant(rotation[k].coeffs().data());
          problem.SetParameterBlockConstant(translation[k].data());
        }
    if (problem.HasParameterBlock(rotation[0].coeffs().data())) {
      problem.SetParameterBlockConstant(rotation[0].coeffs().data());
      problem.SetParameterBlockConstant(translation[0].data());
    }
    for (auto& block : intrinsics) {
      if (!problem.HasParameterBlock(block.data())) continue;
      if (!refine_intrinsics) {
        problem.SetParameterBlockConstant(block.data());
      } else if (cameras[&block - intrinsics.data()]->model() == io::DistortionModel::kNone) {
        problem.SetManifold(block.data(), &focal_and_centre_only);
      }
    }
    const auto rms = [&] {
      double sum = 0;
      for (const ceres::ResidualBlockId id : blocks) {
        double r[2];
        problem.EvaluateResidualBlock(id, false, nullptr, r, nullptr);
        sum += r[0] * r[0] + r[1] * r[1];
      }
      return std::sqrt(sum / std::max<std::size_t>(1, blocks.size()));
    };
    BundlePass p;
    p.name = stage == 0   ? "points"
             : stage == 1 ? "poses and points"
             : stage == 2 ? "intrinsics (trial on 1/" + std::to_string(trial_stride) + " of the tracks)"
                          : "intrinsics";
    p.initial_rms_px = rms();
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::SPARSE_SCHUR;
    // Points alone are separable and need few steps.
    solver.max_num_iterations = stage == 0 ? std::min(o.max_iterations, 3) : o.max_iterations;
    solver.num_threads = o.threads;
    ProgressForwarder forward(o.progress, o.max_iterations);
    solver.callbacks.push_back(&forward);
    // The intrinsics pass is kept only when the data asks for it (see
    // BundleOptions::min_intrinsics_gain): before it, everything is saved.
    if (stage >= 2) {
      saved_rotation = rotation;
      saved_translation = translation;
      saved_points = points;
      saved_intrinsics = intrinsics;
      saved_inertial = inertial;
    }
    ceres::Solver::Summary s;
    ceres::Solve(solver, &problem, &s);
    if (forward.cancelled()) throw Cancelled();
    p.final_rms_px = rms();
    p.iterations = static_cast<int>(s.iterations.size());
    p.report = s.BriefReport();
    const bool gained = p.final_rms_px <= (1 - o.min_intrinsics_gain) * p.initial_rms_px;
    if (stage >= 2 && (!gained || stage == 2)) {
      // Undone: a pass that gained too little, and any trial (a trial that
      // gained is followed by the full pass from the same start).
      rotation = saved_rotation;
      translation = saved_translation;
      points = saved_points;
      intrinsics = saved_intrinsics;
      inertial = saved_inertial;
      p.accepted = stage == 2 && gained;
      summary.intrinsics_refined = false;
      if (stage == 2 && gained) stages.push_back(3);
    }
    if (stage == 3 && gained) summary.intrinsics_refined = true;
    p.seconds = SecondsSince(start);
    for (std::size_t k = 0; k < n; ++k) {
      Eigen::Isometry3d cam0_from_world = Eigen::Isometry3d::Identity();
      cam0_from_world.linear() = rotation[k].normalized().toRotationMatrix();
      cam0_from_world.translation() = translation[k];
      p.world_from_cam0.push_back(cam0_from_world.inverse());
    }
    summary.passes.push_back(p);
    if (stage == 1) {
      double inlier_sum = 0;
      std::size_t inliers = 0;
      for (std::size_t b = 0; b < blocks.size(); ++b) {
        double r[2];
        problem.EvaluateResidualBlock(blocks[b], false, nullptr, r, nullptr);
        if (std::hypot(r[0], r[1]) > o.outlier_px) {
          active[block_observation[b]] = false;
          ++summary.outliers;
        } else {
          inlier_sum += r[0] * r[0] + r[1] * r[1];
          ++inliers;
        }
      }
      summary.inlier_rms_px =
          std::sqrt(inlier_sum / static_cast<double>(std::max<std::size_t>(1, inliers)));
    }
    if (stage == 3 && p.accepted) summary.inlier_rms_px = p.final_rms_px;
  }
  for (const bool a : active) summary.observations += a ? 1 : 0;
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Isometry3d cam0_from_world = Eigen::Isometry3d::Identity();
    cam0_from_world.linear() = rotation[k].normalized().toRotationMatrix();
    cam0_from_world.translation() = translation[k];
    keyframes[k].world_from_cam0 = cam0_from_world.inverse();
  }
  if (inertial) {
    // Into the frame of the refined gravity.
    Eigen::Isometry3d level = Eigen::Isometry3d::Identity();
    level.linear() = inertial->Tilt();
    for (Keyframe& k : keyframes) k.world_from_cam0 = level * k.world_from_cam0;
    for (Eigen::Vector3d& point : points) point = level * point;
    summary.gravity_tilt_deg = inertial->gravity_tilt_rad.norm() * 180 / M_PI;
    summary.first_gyro_bias_rad_s = inertial->bias.front().head<3>();
    summary.first_accel_bias_m_s2 = inertial->bias.front().tail<3>();
  }
  summary.intrinsics_refined = summary.intrinsics_refined && o.refine_intrinsics;
  if (summary.intrinsics_refined) {
    rig.cam0 = FromBlock(rig.cam0, intrinsics[0]);
    rig.cam1 = FromBlock(rig.cam1, intrinsics[1]);
  }
  return summary;
}

}  // namespace flue::recon
