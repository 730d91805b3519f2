#!/usr/bin/env node
// The messages of a flue flight folder, CDR-serialised by
// @foxglove/rosmsg2-serialization, on stdout for write_db3.py: one JSON line
// {"topics": [{name, type, definition, qos}]}, then per message, in stamp order,
// a JSON line {"topic", "ns", "size"} followed by `size` bytes of CDR.
//
//   node cdr_stream.mjs FLIGHT [--image raw|png|jpeg] [--encoding ENC] [--odom CSV]

import fs from "node:fs";

import { flightMessages } from "./flight.mjs";
import { fullDefinition, offeredQos, serialize } from "./ros2_types.mjs";

function writeAll(buffer) {
  let done = 0;
  while (done < buffer.length) {
    try {
      done += fs.writeSync(1, buffer, done, buffer.length - done);
    } catch (e) {
      if (e.code !== "EAGAIN") throw e;
    }
  }
}

function main() {
  const argv = process.argv.slice(2);
  const o = { image: "raw", encoding: "rgb8", odom: "" };
  const positional = [];
  for (let i = 0; i < argv.length; ++i) {
    const key = { "--image": "image", "--encoding": "encoding", "--odom": "odom" }[argv[i]];
    if (key && i + 1 < argv.length) o[key] = argv[++i];
    else if (argv[i].startsWith("--")) throw new Error(`unknown option ${argv[i]}`);
    else positional.push(argv[i]);
  }
  if (positional.length !== 1) throw new Error("usage: cdr_stream.mjs FLIGHT [--image K] [--encoding E] [--odom CSV]");
  const { events } = flightMessages(positional[0], o);
  const topics = new Map();
  for (const e of events) if (!topics.has(e.topic)) topics.set(e.topic, e.type);
  const list = [...topics].map(([name, type]) => ({
    name, type, definition: fullDefinition(type), qos: offeredQos(name === "/tf_static"),
  }));
  writeAll(Buffer.from(JSON.stringify({ topics: list }) + "\n"));
  for (const e of events) {
    const data = serialize(e.type, e.make());
    writeAll(Buffer.from(JSON.stringify({ topic: e.topic, ns: e.ns.toString(), size: data.length }) + "\n"));
    writeAll(data);
  }
}

try {
  main();
} catch (e) {
  console.error(`cdr_stream.mjs: ${e.message}`);
  process.exit(2);
}
