// Damage to an MCAP file as a recorder or a disk leaves it: cut off inside a
// chunk (the recorder lost power) or one flipped byte inside a chunk (its
// CRC32 no longer matches). Records follow the MCAP specification
// (https://mcap.dev/spec): opcode u8, length u64, body; Channel 0x04, Message
// 0x05, Chunk 0x06. @mcap/core has no API for record offsets, hence this walk.
// Each function returns what a reader can still get, for the tests.

import fs from "node:fs";

import lz4 from "lz4js";
import * as zstd from "@foxglove/wasm-zstd";

const kMagicBytes = 8;
const kChannel = 0x04, kMessage = 0x05, kChunk = 0x06, kDataEnd = 0x0f;

function* records(buf, pos, end) {
  while (pos + 9 <= end) {
    const op = buf[pos];
    const len = Number(buf.readBigUInt64LE(pos + 1));
    yield { op, pos, body: pos + 9, end: pos + 9 + len };
    pos += 9 + len;
  }
}

function channelTopic(buf, body) {
  const id = buf.readUInt16LE(body);
  const n = buf.readUInt32LE(body + 4);
  return [id, buf.toString("utf8", body + 8, body + 8 + n)];
}

// The chunk record at `r`: where its records lie and their uncompressed bytes.
function chunkOf(buf, r) {
  const size = Number(buf.readBigUInt64LE(r.body + 16));
  const n = buf.readUInt32LE(r.body + 28);
  const compression = buf.toString("utf8", r.body + 32, r.body + 32 + n);
  const recordsLen = Number(buf.readBigUInt64LE(r.body + 32 + n));
  const start = r.body + 40 + n;
  const stored = buf.subarray(start, start + recordsLen);
  let data = stored;
  if (compression === "zstd") data = Buffer.from(zstd.decompress(stored, size));
  else if (compression === "lz4") data = Buffer.from(lz4.decompress(stored, size));
  return { pos: r.pos, end: r.end, compression, recordsStart: start, data };
}

// Chunks of the data section and every channel's topic.
function layout(buf) {
  const chunks = [];
  const topics = new Map();
  for (const r of records(buf, kMagicBytes, buf.length)) {
    if (r.op === kDataEnd) break;
    if (r.op === kChannel) topics.set(...channelTopic(buf, r.body));
    if (r.op !== kChunk) continue;
    const c = chunkOf(buf, r);
    c.messages = {};
    c.recordEnds = [];  // [end offset in c.data, topic] of each message
    for (const inner of records(c.data, 0, c.data.length)) {
      if (inner.op === kChannel) topics.set(...channelTopic(c.data, inner.body));
      if (inner.op !== kMessage) continue;
      const topic = topics.get(c.data.readUInt16LE(inner.body));
      c.messages[topic] = (c.messages[topic] ?? 0) + 1;
      c.recordEnds.push([inner.end, topic]);
    }
    chunks.push(c);
  }
  if (chunks.length < 2) throw new Error("damage needs a chunked MCAP of two chunks or more");
  return chunks;
}

function sum(chunks) {
  const out = {};
  for (const c of chunks) for (const [t, n] of Object.entries(c.messages)) out[t] = (out[t] ?? 0) + n;
  return out;
}

// The chunk nearest `fraction` of the file (never the first or the last).
function pick(chunks, bytes, fraction) {
  const target = fraction * bytes;
  let i = chunks.findIndex((c) => c.end > target);
  if (i < 0) i = chunks.length - 1;
  return Math.min(Math.max(i, 1), chunks.length - 1);
}

// Cuts the file inside the records of the chunk at `fraction` of the file.
export async function truncate(path, fraction) {
  await zstd.isLoaded;
  const buf = fs.readFileSync(path);
  const chunks = layout(buf);
  const i = pick(chunks, buf.length, fraction);
  const c = chunks[i];
  const cut = c.recordsStart + Math.floor((c.end - c.recordsStart) / 2);
  const beforeCut = sum(chunks.slice(0, i));
  if (c.compression === "") {
    for (const [end, topic] of c.recordEnds)
      if (c.recordsStart + end <= cut) beforeCut[topic] = (beforeCut[topic] ?? 0) + 1;
  }
  fs.truncateSync(path, cut);
  return {
    cut_at: cut, bytes_before: buf.length, chunk: i, chunk_pos: c.pos,
    chunk_compression: c.compression || "none", messages_in_chunk: c.messages,
    messages_before_chunk: sum(chunks.slice(0, i)), messages_before_cut: beforeCut,
  };
}

// Flips one byte in the middle of the records of the chunk at `fraction` of the file.
export async function flipByte(path, fraction) {
  await zstd.isLoaded;
  const buf = fs.readFileSync(path);
  const chunks = layout(buf);
  const i = pick(chunks, buf.length, fraction);
  const c = chunks[i];
  const at = c.recordsStart + Math.floor((c.end - c.recordsStart) / 2);
  buf[at] ^= 0xff;
  fs.writeFileSync(path, buf);
  return {
    flipped_at: at, chunk: i, chunk_pos: c.pos, chunk_compression: c.compression || "none",
    messages_in_chunk: c.messages, messages: sum(chunks),
  };
}
