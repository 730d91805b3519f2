#include "tests/support/sensor_flight.h"

#include <cmath>

#include "simulation/chimney_defects.h"
#include "simulation/chimney_presets.h"
#include "simulation/noise.h"

namespace flue::io::testing {

namespace {
constexpr std::int64_t kStartNs = 1'700'000'000'000'000'000LL;
}

SensorFlight SimulateSensorFlight(const SensorFlightOptions& o) {
  const sim::ChimneyParams params = sim::PresetParams(o.preset);
  const sim::Chimney chimney(params, sim::GenerateDefects(params, 0, 1));
  sim::HelixOptions helix;
  helix.speed_mps = o.speed_mps;
  helix.overlap = o.overlap;
  helix.standoff_m = o.standoff_m;
  const sim::HelixPath path(chimney, helix);
  SensorFlight flight;
  flight.duration_s = o.duration_s > 0 ? o.duration_s : path.DurationS();
  std::vector<StampedPose> truth;
  for (int k = -50;; ++k) {
    const double t = k / 100.0;
    if (t > flight.duration_s + 0.5) break;
    truth.push_back({kStartNs + std::llround(t * 1e9), path.WorldFromBody(t)});
  }
  flight.truth = Trajectory(std::move(truth));
  flight.imu = sim::SimulateImu(path, kStartNs, -0.5, flight.duration_s + 0.5, sim::ImuSimOptions(),
                                sim::Hash(o.seed, 0x1a0));
  flight.sources = sim::SimulatePoseSources(path, kStartNs, flight.duration_s, params.z_min_m,
                                            o.sources, sim::Hash(o.seed, 0x5005ce));
  return flight;
}

}  // namespace flue::io::testing
