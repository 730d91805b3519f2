// ROS 2 message types for the test writers: the complete "ros2msg" definition
// text of a type, assembled from the .msg files in msg/ (copied verbatim from
// ros2/common_interfaces, ros2/geometry2 and ros2/rcl_interfaces) exactly as
// rosbag2 does it (rosbag2_cpp LocalMessageDefinitionSource::get_full_text:
// the type's own text, then each dependency not yet seen, depth first, in
// sorted order, each after "\n" + 80 '=' + "\nMSG: <pkg>/<Type>\n"), and a
// CDR serialiser for it from @foxglove/rosmsg2-serialization.

import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

import { parse } from "@foxglove/rosmsg";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";

const kMsgDir = path.join(path.dirname(fileURLToPath(import.meta.url)), "msg");
const kPrimitives = new Set([
  "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
  "uint32", "int64", "uint64", "string",
]);
// rosbag2's MSG_FIELD_TYPE_REGEX: the type at the start of a field line.
const kFieldType = /(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+/g;
const kDelimiter = "=".repeat(80) + "\n";

// "sensor_msgs/msg/Image" or "sensor_msgs/Image" -> ["sensor_msgs", "Image"].
function splitType(type) {
  const m = /^([a-zA-Z0-9_]+)\/(?:msg\/)?([a-zA-Z0-9_]+)$/.exec(type);
  if (!m) throw new Error(`not a ROS message type name: ${type}`);
  return [m[1], m[2]];
}

function msgText(type) {
  const [pkg, name] = splitType(type);
  const file = path.join(kMsgDir, pkg, "msg", `${name}.msg`);
  if (!fs.existsSync(file)) throw new Error(`no definition of ${type} (${file})`);
  return fs.readFileSync(file, "utf8");
}

function dependencies(text, pkg) {
  const deps = new Set();
  for (const m of text.matchAll(kFieldType)) {
    const t = m[1];
    if (kPrimitives.has(t)) continue;
    deps.add(t.includes("/") ? t : `${pkg}/${t}`);
  }
  return [...deps].sort();  // std::set<std::string> order
}

// The complete ros2msg definition of `type` ("sensor_msgs/msg/Image").
export function fullDefinition(type) {
  const seen = new Set();
  const append = (t) => {
    const text = msgText(t);
    let result = text;
    for (const dep of dependencies(text, splitType(t)[0])) {
      if (seen.has(dep)) continue;
      seen.add(dep);
      result += "\n" + kDelimiter + "MSG: " + dep + "\n" + append(dep);
    }
    return result;
  };
  return append(type);
}

const writers = new Map();

// CDR bytes (with the 4-byte encapsulation header) of `message` as a `type`.
export function serialize(type, message) {
  let writer = writers.get(type);
  if (!writer) {
    writer = new MessageWriter(parse(fullDefinition(type), { ros2: true }));
    writers.set(type, writer);
  }
  return writer.writeMessage(message);
}

// The QoS rosbag2 records for a topic (offered_qos_profiles, YAML as rosbag2
// version 8 metadata writes it); latched topics such as /tf_static are
// transient local (durability 1), the rest volatile (2).
export function offeredQos(latched) {
  const inf = "    sec: 9223372036\n    nsec: 854775807\n";
  return (
    "- history: 3\n  depth: 0\n  reliability: 1\n" +
    `  durability: ${latched ? 1 : 2}\n` +
    `  deadline:\n${inf}  lifespan:\n${inf}  liveliness: 1\n` +
    `  liveliness_lease_duration:\n${inf}  avoid_ros_namespace_conventions: false`
  );
}
