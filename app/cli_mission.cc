// flue mission upload PLAN --to udp:HOST:PORT: send a QGroundControl plan to the
// vehicle by the MAVLink mission protocol.

#include <cstdio>

#include "app/commands.h"
#include "io/mavlink_signing.h"
#include "io/mission.h"
#include "io/mission_upload.h"

namespace flue::app {

namespace {

struct UploadArgs {
  std::string plan_file;
  std::string to;
  int timeout_ms = 1500;
  int deadline_s = 120;
  std::string signing_key_file;
  int target_system = 1;
  int target_component = 1;
  io::UploadOptions options;
};

int RunUpload(UploadArgs& args, CommandContext& context) {
  const io::Mission mission = io::ReadQgcPlan(args.plan_file);
  args.options.timeout = std::chrono::milliseconds(args.timeout_ms);
  args.options.deadline = std::chrono::seconds(args.deadline_s);
  if (!args.signing_key_file.empty())
    args.options.signing =
        io::mavlink::Signing{io::mavlink::ReadSigningKey(args.signing_key_file), 0};
  args.options.target_system = static_cast<std::uint8_t>(args.target_system);
  args.options.target_component = static_cast<std::uint8_t>(args.target_component);
  args.options.progress = context.progress->Callback();
  const auto link = io::OpenMavlinkLink(args.to);
  const io::UploadSummary s = io::UploadMission(mission, *link, args.options);
  context.progress->Finish();
  std::printf(
      "uploaded %zu items to system %d at %s: accepted (MAV_MISSION_ACCEPTED) in %.2f s, %zu "
      "messages, "
      "%zu resent%s\n",
      s.items, args.target_system, args.to.c_str(), s.seconds, s.messages_sent, s.resent,
      args.options.signing ? ", signed" : "");
  return kExitOk;
}

}  // namespace

void AddMissionCommand(CLI::App& app, CommandContext& context) {
  CLI::App* mission = app.add_subcommand("mission", "Send missions to the vehicle");
  mission->require_subcommand(1);
  auto args = std::make_shared<UploadArgs>();
  CLI::App* upload = mission->add_subcommand(
      "upload",
      "Upload a QGroundControl .plan by the MAVLink mission protocol (MISSION_COUNT, "
      "MISSION_REQUEST_INT/MISSION_REQUEST, MISSION_ITEM_INT, MISSION_ACK)");
  upload->add_option("PLAN", args->plan_file, ".plan file (flue plan coverage / reinspect)")
      ->required()
      ->check(CLI::ExistingFile);
  upload->add_option("--to", args->to, "udp:HOST:PORT or serial:DEVICE:BAUD")->required();
  upload->add_option("--target-system", args->target_system, "Vehicle system id")
      ->capture_default_str()
      ->check(CLI::Range(1, 255));
  upload->add_option("--target-component", args->target_component, "Vehicle component id")
      ->capture_default_str()
      ->check(CLI::Range(0, 255));
  upload->add_option("--timeout-ms", args->timeout_ms, "Wait for each reply, ms")
      ->capture_default_str()
      ->check(CLI::Range(10, 60000));
  upload->add_option("--retries", args->options.retries, "Re-sends before giving up")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  upload
      ->add_option("--deadline-s", args->deadline_s,
                   "The whole upload ends after this many seconds, whatever the vehicle sends")
      ->capture_default_str()
      ->check(CLI::Range(1, 3600));
  upload
      ->add_option("--max-no-progress", args->options.max_unproductive,
                   "Messages in a row from the vehicle that bring no new item request "
                   "(HEARTBEATs, repeated requests, refused frames) before giving up")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  upload->add_option(
      "--signing-key", args->signing_key_file,
      "MAVLink 2 message signing: sign every frame (link id 0) and refuse replies that are "
      "unsigned, signed with another key or replayed. FILE holds 64 hex digits (the 32-byte "
      "key), exactly 32 raw bytes, or else a one-line passphrase whose SHA-256 is the key (as "
      "Mission Planner and MAVProxy derive it)");
  upload->callback(
      [args, &context] { context.run = [args, &context] { return RunUpload(*args, context); }; });
}

}  // namespace flue::app
