// flue fuse: pose sources and the IMU into one trajectory, with the baselines.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "io/error.h"
#include "pipeline/fuse_job.h"

namespace flue::app {

namespace {

// "NAME=VALUE" -> name, value; flue::InputError naming the flag otherwise.
std::pair<std::string, std::string> SplitAssignment(const std::string& flag,
                                                    const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError(flag + " '" + text + "': expected NAME=VALUE");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

double ParseNumber(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v))
    throw InputError(flag + ": '" + text + "' is not a number");
  return v;
}

pipeline::FuseSourceSpec& Named(const std::string& flag, const std::string& name,
                                std::vector<pipeline::FuseSourceSpec>& sources) {
  for (pipeline::FuseSourceSpec& s : sources)
    if (s.name == name) return s;
  throw InputError(flag + ": no source is named '" + name + "'");
}

struct FuseFlags {
  std::vector<std::string> sources, sigmas, offsets, relative, estimate_offsets, extrinsics;
  pipeline::FuseJobOptions options;
  double default_rotation_deg = 1;
  bool no_baselines = false;
};

void Fill(FuseFlags& f) {
  for (const std::string& text : f.sources) {
    pipeline::FuseSourceSpec spec;
    const std::size_t eq = text.find('=');
    if (eq != std::string::npos && eq > 0) {
      spec.name = text.substr(0, eq);
      spec.path = text.substr(eq + 1);
    } else {
      spec.path = text;
      spec.name = std::filesystem::path(text).stem().string();
    }
    if (!std::filesystem::exists(spec.path)) throw InputError(spec.path + ": no such file");
    f.options.sources.push_back(spec);
  }
  for (const std::string& text : f.sigmas) {
    const auto [name, value] = SplitAssignment("--sigma", text);
    const std::size_t comma = value.find(',');
    if (comma == std::string::npos)
      throw InputError("--sigma '" + text + "': expected NAME=POS_M,ROT_DEG");
    pipeline::FuseSourceSpec& s = Named("--sigma", name, f.options.sources);
    s.position_sigma_m = ParseNumber("--sigma", value.substr(0, comma));
    s.rotation_sigma_deg = ParseNumber("--sigma", value.substr(comma + 1));
    if (!(s.position_sigma_m > 0 && s.rotation_sigma_deg > 0))
      throw InputError("--sigma '" + text + "': both deviations must be positive");
  }
  for (const std::string& text : f.offsets) {
    const auto [name, value] = SplitAssignment("--time-offset", text);
    Named("--time-offset", name, f.options.sources).time_offset_s =
        ParseNumber("--time-offset", value);
  }
  for (const std::string& text : f.extrinsics) {
    const auto [name, value] = SplitAssignment("--extrinsic", text);
    std::vector<double> v;
    std::size_t start = 0;
    while (start <= value.size()) {
      const std::size_t comma = std::min(value.find(',', start), value.size());
      v.push_back(ParseNumber("--extrinsic", value.substr(start, comma - start)));
      start = comma + 1;
    }
    const Eigen::Quaterniond q(v.size() == 7 ? v[3] : 0, v.size() == 7 ? v[4] : 0,
                               v.size() == 7 ? v[5] : 0, v.size() == 7 ? v[6] : 0);
    if (v.size() != 7 || std::abs(q.norm() - 1) > 1e-3) {
      throw InputError("--extrinsic '" + text +
                       "': expected NAME=TX,TY,TZ,QW,QX,QY,QZ (body_from_sensor, unit quaternion)");
    }
    Eigen::Isometry3d& t = Named("--extrinsic", name, f.options.sources).body_from_sensor;
    t.linear() = q.normalized().toRotationMatrix();
    t.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  for (const std::string& name : f.estimate_offsets)
    Named("--estimate-offset", name, f.options.sources).estimate_time_offset = true;
  for (const std::string& name : f.relative)
    Named("--relative", name, f.options.sources).relative = true;
  f.options.fusion.default_noise.rotation_rad = f.default_rotation_deg * M_PI / 180;
  f.options.fusion.baselines = !f.no_baselines;
}

void Print(const pipeline::FuseJobOptions& o, const pipeline::FuseJobSummary& s) {
  for (const fusion::SourceReport& r : s.result.sources) {
    std::printf("%-10s %6zu rows %6.1f Hz  residual %.4f m %.3f deg  %zu outlier episode(s)%s\n",
                r.name.c_str(), r.rows, r.rate_hz, r.position_rms_m, r.rotation_rms_deg,
                r.episodes.size(),
                r.time_offset_estimated
                    ? (", clock offset " + std::to_string(r.time_offset_s * 1e3) + " ms").c_str()
                    : "");
  }
  for (const pipeline::MethodAccuracy& m : s.accuracy) {
    std::printf("%-10s ATE %.4f m  max yaw error %.2f deg\n", m.method.c_str(),
                m.accuracy.ate_rmse_m, m.accuracy.yaw_max_deg);
  }
  std::printf(
      "fused %zu poses (smoother states at %.3g Hz) in %.2f s (smoother %.2f s); wrote "
      "%s/fused.csv, "
      "fused.tum, report.json, plot.png\n",
      s.result.fused.size(), s.result.state_rate_hz, s.seconds_total, s.result.seconds_smoother,
      o.out_dir.c_str());
}

}  // namespace

void AddFuseCommand(CLI::App& app, CommandContext& context) {
  auto f = std::make_shared<FuseFlags>();
  CLI::App* cmd = app.add_subcommand(
      "fuse",
      "Fuse pose sources (laser tracking, visual odometry, AprilTags...) and the IMU into one "
      "trajectory with a batch smoother (Ceres factor graph: IMU preintegration, robust pose "
      "factors, noise estimated from the residuals). Beside it, the same inputs through an "
      "error-state Kalman filter and the variance-weighted average. Writes OUT/fused.csv "
      "(EuRoC), fused.tum, baselines/, report.json (per source: rows, rate, residuals, outlier "
      "episodes with times; per method: ATE and largest yaw error with --truth) and plot.png.");
  cmd->footer(
      "Example, on a flight from `flue simulate`:\n  flue fuse F/sources/laser.csv "
      "F/sources/vo.csv F/sources/tags.csv --relative vo --imu F/mav0/imu0 \\\n"
      "    --truth F/ground_truth/trajectory.csv --out F/fused\nExit codes: 0 done, 2 bad "
      "input (the message names the file and row), 1 internal failure.");
  cmd->add_option("SOURCE", f->sources,
                  "Pose source [NAME=]FILE: EuRoC pose CSV or TUM, world_from_body (name: the "
                  "file's stem), e.g. laser=FLIGHT/sources/laser.csv")
      ->required();
  cmd->add_option("--imu", f->options.imu_dir,
                  "The flight's IMU folder (FLIGHT/mav0/imu0: data.csv and sensor.yaml); the IMU "
                  "frame is the sources' body frame")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", f->options.out_dir, "Output folder")->required();
  cmd->add_option("--truth", f->options.truth_path,
                  "True trajectory (EuRoC CSV or TUM), for the ATE and yaw errors in report.json")
      ->check(CLI::ExistingFile);
  cmd->add_option("--sigma", f->sigmas,
                  "NAME=POS_M,ROT_DEG: a source's noise (per axis) instead of estimating it; for "
                  "a --relative source, per sqrt(s)")
      ->allow_extra_args(false);
  cmd->add_option("--time-offset", f->offsets,
                  "NAME=SECONDS added to a source's stamps to put them on the IMU's clock")
      ->allow_extra_args(false);
  cmd->add_option("--extrinsic", f->extrinsics,
                  "NAME=TX,TY,TZ,QW,QX,QY,QZ: where the source's frame sits on the body (IMU), "
                  "body_from_sensor; its rows are then world_from_sensor")
      ->allow_extra_args(false);
  cmd->add_option("--estimate-offset", f->estimate_offsets,
                  "NAME of an absolute source whose clock offset the smoother estimates (with "
                  "--imu; up to about 0.1 s beyond --time-offset; report.json gives it)")
      ->allow_extra_args(false);
  cmd->add_option("--relative", f->relative,
                  "NAME of an odometry source (drifts): the smoother trusts its motion, not its "
                  "position")
      ->allow_extra_args(false);
  cmd->add_option("--state-rate", f->options.fusion.state_rate_hz,
                  "Smoother states per second (0: 2 with --imu, 10 without)")
      ->capture_default_str();
  cmd->add_option("--passes", f->options.fusion.noise_passes,
                  "1: the given/default noise only; 2: again with the noise estimated from the "
                  "first pass's residuals")
      ->capture_default_str();
  cmd->add_option("--default-sigma-m", f->options.fusion.default_noise.position_m,
                  "First-pass position noise of sources without --sigma, m")
      ->capture_default_str();
  cmd->add_option("--default-sigma-deg", f->default_rotation_deg,
                  "First-pass rotation noise of sources without --sigma, deg")
      ->capture_default_str();
  cmd->add_option("--outlier-sigmas", f->options.fusion.outlier_sigmas,
                  "A row whose residual exceeds this many sigmas is an outlier (episodes: runs of "
                  "them)")
      ->capture_default_str();
  cmd->add_flag("--no-baselines", f->no_baselines, "Skip the Kalman filter and the average");
  cmd->callback([f, &context] {
    context.run = [f, &context] {
      Fill(*f);
      f->options.progress = context.progress->Callback();
      const pipeline::FuseJobSummary s = pipeline::RunFuse(f->options);
      context.progress->Finish();
      Print(f->options, s);
      return kExitOk;
    };
  });
}

}  // namespace flue::app
