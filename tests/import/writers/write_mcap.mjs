#!/usr/bin/env node
// Writes a flue flight folder as a ROS 2 MCAP recording with @mcap/core and
// @foxglove/rosmsg2-serialization, the libraries Foxglove's tools write with,
// shaped as rosbag2's MCAP storage plugin writes it (profile "ros2", schemas
// "ros2msg" with the complete definition text, channels "cdr" with
// offered_qos_profiles metadata, log time = publish time = header stamp).
//
//   node write_mcap.mjs FLIGHT OUT.mcap [--compression zstd|lz4|none] [--no-summary]
//        [--no-chunks] [--chunk-size BYTES] [--image raw|png|jpeg]
//        [--encoding mono8|rgb8|bgr8|bayer_rggb8|mono16] [--odom CSV]
//        [--truncate-at FRACTION | --flip-byte-at FRACTION]
//
// --truncate-at cuts the file inside the records of the chunk at FRACTION of
// the file; --flip-byte-at inverts one byte in the middle of that chunk's
// records (its CRC32 no longer matches). Both print one JSON line on stdout
// saying where, and which messages a reader can still get (mcap_damage.mjs).

import fs from "node:fs";

import { McapWriter } from "@mcap/core";
import lz4 from "lz4js";
import * as zstd from "@foxglove/wasm-zstd";

import { flightMessages } from "./flight.mjs";
import { flipByte, truncate } from "./mcap_damage.mjs";
import { fullDefinition, offeredQos, serialize } from "./ros2_types.mjs";

const usage =
  "usage: write_mcap.mjs FLIGHT OUT.mcap [--compression zstd|lz4|none] [--no-summary] [--no-chunks]\n" +
  "       [--chunk-size BYTES] [--image raw|png|jpeg] [--encoding mono8|rgb8|bgr8|bayer_rggb8|mono16] [--odom CSV]\n" +
  "       [--truncate-at FRACTION | --flip-byte-at FRACTION]";

function fraction(option, text) {
  const f = Number(text);
  if (!(f > 0 && f < 1)) throw new Error(`${option} wants a fraction in (0, 1), not ${text}`);
  return f;
}

function parseArgs(argv) {
  const o = { compression: "zstd", summary: true, chunks: true, chunkSize: 1 << 20, image: "raw", encoding: "rgb8", odom: "" };
  const positional = [];
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value\n${usage}`);
      return argv[++i];
    };
    if (a === "--compression") o.compression = value();
    else if (a === "--no-summary") o.summary = false;
    else if (a === "--no-chunks") o.chunks = false;
    else if (a === "--chunk-size") o.chunkSize = Number(value());
    else if (a === "--image") o.image = value();
    else if (a === "--encoding") o.encoding = value();
    else if (a === "--odom") o.odom = value();
    else if (a === "--truncate-at") o.truncateAt = fraction(a, value());
    else if (a === "--flip-byte-at") o.flipByteAt = fraction(a, value());
    else if (a.startsWith("--")) throw new Error(`unknown option ${a}\n${usage}`);
    else positional.push(a);
  }
  if (positional.length !== 2) throw new Error(usage);
  if (!["zstd", "lz4", "none"].includes(o.compression)) throw new Error(`--compression ${o.compression}\n${usage}`);
  [o.flight, o.out] = positional;
  if (o.truncateAt !== undefined && o.flipByteAt !== undefined)
    throw new Error("--truncate-at or --flip-byte-at, not both");
  return o;
}

// A synchronous file writable: @mcap/core awaits every write in order.
class FileWritable {
  constructor(path) {
    this.fd = fs.openSync(path, "w");
    this.pos = 0n;
  }
  async write(buffer) {
    let done = 0;
    while (done < buffer.length) done += fs.writeSync(this.fd, buffer, done, buffer.length - done);
    this.pos += BigInt(buffer.length);
  }
  position() {
    return this.pos;
  }
  close() {
    fs.closeSync(this.fd);
  }
}

function compressor(kind) {
  if (kind === "zstd") return (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) });
  if (kind === "lz4") return (data) => ({ compression: "lz4", compressedData: lz4.compress(data) });
  return undefined;  // chunks stored with compression ""
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  await zstd.isLoaded;
  const { events, odomFile } = flightMessages(o.flight, o);
  const out = new FileWritable(o.out);
  const s = o.summary;
  const writer = new McapWriter({
    writable: out,
    useChunks: o.chunks,
    chunkSize: o.chunkSize,
    compressChunk: compressor(o.compression),
    useStatistics: s,
    useSummaryOffsets: s,
    useChunkIndex: s,
    useMessageIndex: s,
    useAttachmentIndex: s,
    useMetadataIndex: s,
    repeatSchemas: s,
    repeatChannels: s,
  });
  const version = JSON.parse(fs.readFileSync(new URL("./node_modules/@mcap/core/package.json", import.meta.url))).version;
  await writer.start({ profile: "ros2", library: `flue tests/import/writers (@mcap/core ${version})` });
  const channels = new Map();
  const schemas = new Map();
  const counts = new Map();
  for (const e of events) {
    if (!schemas.has(e.type))
      schemas.set(e.type, await writer.registerSchema({
        name: e.type, encoding: "ros2msg", data: new TextEncoder().encode(fullDefinition(e.type)),
      }));
    if (!channels.has(e.topic)) {
      const metadata = new Map([["offered_qos_profiles", offeredQos(e.topic === "/tf_static")]]);
      channels.set(e.topic, await writer.registerChannel({
        topic: e.topic, schemaId: schemas.get(e.type), messageEncoding: "cdr", metadata,
      }));
    }
    const n = counts.get(e.topic) ?? 0;
    counts.set(e.topic, n + 1);
    await writer.addMessage({
      channelId: channels.get(e.topic), sequence: n, logTime: e.ns, publishTime: e.ns,
      data: serialize(e.type, e.make()),
    });
  }
  await writer.end();
  out.close();
  const topics = [...counts].map(([t, n]) => `${t} ${n}`).join(", ");
  console.error(`wrote ${o.out}: ${events.length} messages (${topics}); /filter/odom from ${odomFile}`);
  if (o.truncateAt !== undefined) console.log(JSON.stringify(await truncate(o.out, o.truncateAt)));
  if (o.flipByteAt !== undefined) console.log(JSON.stringify(await flipByte(o.out, o.flipByteAt)));
}

main().catch((e) => {
  console.error(`write_mcap.mjs: ${e.message}`);
  process.exit(2);
});
