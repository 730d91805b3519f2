// A fake vehicle for flue's mission-upload tests, built on node-mavlink (an
// independent MAVLink implementation): it answers the mission protocol as an
// autopilot does, over UDP on loopback, losing and duplicating packets on purpose.
//
//   node fake_vehicle.mjs --port P [--mode normal|silent|nack|heartbeat|loop0] [--drop 0.2]
//        [--dup 0.1] [--request int|legacy] [--retry-ms 100] [--delay-ms 0] [--seed 1]
//        [--heartbeat-ms 0] [--signing-key HEX [--reply-key HEX|none]] --out ITEMS.json
//
// Prints "ready" once listening. Writes the stored items to --out when a whole
// mission was received, then keeps answering (a lost ACK is sent again).
// Misbehaving vehicles: heartbeat (only HEARTBEATs, every --heartbeat-ms, 50 by
// default), loop0 (asks for item 0 whatever it gets); --delay-ms holds each reply.
// Signing (MAVLink 2 message signing, node-mavlink's MavLinkPacketSignature):
// with --signing-key (64 hex digits) it drops every frame that is unsigned,
// signed with another key or replayed, counting them in ITEMS.json.refused.json,
// and signs its replies with that key, or with --reply-key (none: unsigned).

import dgram from 'node:dgram'
import { writeFileSync } from 'node:fs'
import { PassThrough } from 'node:stream'
import {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkPacketSignature, MavLinkProtocolV2, common,
  minimal,
} from 'node-mavlink'

const args = Object.fromEntries(process.argv.slice(2).reduce((pairs, v, i, a) =>
  (v.startsWith('--') ? [...pairs, [v.slice(2), a[i + 1]]] : pairs), []))
const port = Number(args.port)
const mode = args.mode ?? 'normal'
const drop = Number(args.drop ?? 0)
const dup = Number(args.dup ?? 0)
const legacy = args.request === 'legacy'
const retryMs = Number(args['retry-ms'] ?? 100)
const delayMs = Number(args['delay-ms'] ?? 0)
const heartbeatMs = Number(args['heartbeat-ms'] ?? (mode === 'heartbeat' ? 50 : 0))
const signingKey = args['signing-key'] ? Buffer.from(args['signing-key'], 'hex') : null
const replyKeyArg = args['reply-key'] ?? args['signing-key']
const replyKey = replyKeyArg && replyKeyArg !== 'none' ? Buffer.from(replyKeyArg, 'hex') : null

// Seeded PRNG (mulberry32) so a run is repeatable.
let state = Number(args.seed ?? 1) >>> 0
const random = () => {
  state = (state + 0x6D2B79F5) >>> 0
  let t = state
  t = Math.imul(t ^ (t >>> 15), t | 1)
  t ^= t + Math.imul(t ^ (t >>> 7), t | 61)
  return ((t ^ (t >>> 14)) >>> 0) / 4294967296
}

const protocol = new MavLinkProtocolV2(1, 1, replyKey ? MavLinkProtocolV2.IFLAG_SIGNED : 0)
const socket = dgram.createSocket('udp4')
let peer = null
let sequence = 0
let items = []
let expected = -1      // next seq to ask for; -1 when idle
let done = false
let lastProgress = Date.now()

// Signature timestamps (10 us since 2015) strictly increase on our stream.
let signingTimestamp = 0
function sign(bytes) {
  const signed = protocol.sign(bytes, 0, replyKey)
  const signer = new MavLinkPacketSignature(signed)
  signingTimestamp = Math.max((Date.now() - Date.UTC(2015, 0, 1)) * 100, signingTimestamp + 1)
  signer.timestamp = signingTimestamp
  signer.signature = signer.calculate(replyKey)
  return signed
}

function send(message) {
  if (!peer || mode === 'silent') return
  let bytes = protocol.serialize(message, sequence++ & 0xff)
  if (replyKey) bytes = sign(bytes)
  const copies = random() < dup ? 2 : 1
  for (let i = 0; i < copies; ++i) {
    if (random() >= drop) {
      if (delayMs > 0) setTimeout(() => socket.send(bytes, peer.port, peer.address), delayMs)
      else socket.send(bytes, peer.port, peer.address)
    }
  }
}

// Incoming frames that fail the signature check, by reason.
const refused = { unsigned: 0, wrongKey: 0, replayed: 0 }
const lastTimestamp = new Map()  // by system, component, link
function refuse(reason) {
  refused[reason] += 1
  writeFileSync(args.out + '.refused.json', JSON.stringify(refused))
  return false
}
function accepted(packet) {
  if (!signingKey) return true
  if (!packet.signature || !(packet.header.incompatibilityFlags & MavLinkProtocolV2.IFLAG_SIGNED))
    return refuse('unsigned')
  if (!packet.signature.matches(signingKey)) return refuse('wrongKey')
  const stream = `${packet.header.sysid}/${packet.header.compid}/${packet.signature.linkId}`
  if (packet.signature.timestamp <= (lastTimestamp.get(stream) ?? -1)) return refuse('replayed')
  lastTimestamp.set(stream, packet.signature.timestamp)
  return true
}

function request(seq) {
  const m = legacy ? new common.MissionRequest() : new common.MissionRequestInt()
  m.targetSystem = 255
  m.targetComponent = 190
  m.seq = seq
  m.missionType = 0
  send(m)
}

function ack(type) {
  const m = new common.MissionAck()
  m.targetSystem = 255
  m.targetComponent = 190
  m.type = type
  m.missionType = 0
  send(m)
}

const input = new PassThrough()
const reader = input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser())
reader.on('data', packet => {
  if (!accepted(packet)) return
  const id = packet.header.msgid
  if (mode === 'heartbeat') return
  if (mode === 'loop0' && (id === common.MissionCount.MSG_ID || id === common.MissionItemInt.MSG_ID))
    return request(0)
  if (id === common.MissionCount.MSG_ID) {
    const m = packet.protocol.data(packet.payload, common.MissionCount)
    if (mode === 'nack') return ack(4)  // MAV_MISSION_NO_SPACE
    items = new Array(m.count)
    expected = 0
    done = false
    lastProgress = Date.now()
    request(0)
  } else if (id === common.MissionItemInt.MSG_ID) {
    const m = packet.protocol.data(packet.payload, common.MissionItemInt)
    if (done) return ack(0)  // our ACK was lost: say it again
    if (m.seq !== expected) return request(expected)
    items[m.seq] = {
      seq: m.seq, command: m.command, frame: m.frame, autocontinue: m.autocontinue,
      params: [m.param1, m.param2, m.param3, m.param4], x: m.x, y: m.y, z: m.z,
    }
    expected += 1
    lastProgress = Date.now()
    if (expected === items.length) {
      done = true
      expected = -1
      writeFileSync(args.out, JSON.stringify(items))
      ack(0)  // MAV_MISSION_ACCEPTED
    } else {
      request(expected)
    }
  }
})

socket.on('message', (bytes, rinfo) => {
  peer = rinfo
  if (random() < drop) return  // lost on the way in
  input.write(bytes)
})

// The vehicle's own timeout: ask again for the item it is waiting for.
setInterval(() => {
  if (expected >= 0 && Date.now() - lastProgress > retryMs) {
    lastProgress = Date.now()
    request(expected)
  }
}, 10)

if (heartbeatMs > 0) {
  setInterval(() => {
    const m = new minimal.Heartbeat()
    m.type = 2  // MAV_TYPE_QUADROTOR
    m.autopilot = 12  // MAV_AUTOPILOT_PX4
    m.systemStatus = 3  // MAV_STATE_STANDBY
    m.mavlinkVersion = 3
    send(m)
  }, heartbeatMs)
}

socket.bind(port, '127.0.0.1', () => console.log('ready'))
