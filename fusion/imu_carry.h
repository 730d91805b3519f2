#pragma once

// Carrying states with the IMU between their times: Forster's increments from a
// state's time to any later time (snapshots of one preintegration pass), and the
// fused trajectory at any rate from the smoother's sparse states.

#include <cstdint>
#include <functional>
#include <vector>

#include "fusion/smoother.h"
#include "reconstruction/imu_preintegration.h"

namespace flue::fusion {

// Preintegrates [t0_ns, t1_ns] (each sample held until the next one), calling
// at(i, increments) for each times_ns[i] (increasing, inside [t0, t1]) with the
// increments from t0 to that time. *cursor is an index into `imu` at or before t0,
// advanced for the next interval. Throws flue::InputError when the samples do not
// cover [t0, t1].
recon::ImuPreintegration PreintegrateWithSnapshots(
    const std::vector<io::ImuSample>& imu, std::int64_t t0_ns, std::int64_t t1_ns,
    const recon::PreintegrationOptions& options, const std::vector<std::int64_t>& times_ns,
    const std::function<void(std::size_t, const recon::ImuPreintegration&)>& at,
    std::size_t* cursor);

// The pose of `state` carried by increments over dt_s:
// R = R_a dR, p = p_a + v_a dt + g dt^2 / 2 + R_a dp.
Eigen::Isometry3d Carry(const SmootherState& state, const recon::ImuPreintegration& increments,
                        const Eigen::Vector3d& gravity_in_world);

// The trajectory at times_ns (increasing, inside the states' span): each time
// carried from the state before it with the IMU, and the small disagreement with the
// next state at the interval's end spread linearly over the interval, so the curve is
// continuous. Without IMU samples, the states interpolated (linear, SLERP).
io::Trajectory DenseTrajectory(const FusionInput& input, const std::vector<SmootherState>& states,
                               const std::vector<std::int64_t>& times_ns);

}  // namespace flue::fusion
