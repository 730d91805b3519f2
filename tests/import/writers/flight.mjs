// A flue flight folder (EuRoC layout, io/dataset.h) as the time-ordered ROS 2
// messages a vehicle would have recorded: /cam0 and /cam1 images with their
// camera_info, /imu0, /laser/pose (poses.csv), /filter/odom (the first
// sources/*.csv, else poses.csv) and /tf_static (imu -> cam0, cam1 from the
// camchain). Images are read when their message is written.

import fs from "node:fs";
import path from "node:path";

import { decode as decodePng, encode as encodePng } from "fast-png";
import jpeg from "jpeg-js";
import YAML from "yaml";

export const kEncodings = ["mono8", "rgb8", "bgr8", "bayer_rggb8", "mono16"];

// Rows of a EuRoC CSV ('#' header lines skipped), each an array of strings.
function readCsv(file) {
  return fs
    .readFileSync(file, "utf8")
    .split("\n")
    .map((l) => l.trim())
    .filter((l) => l && !l.startsWith("#"))
    .map((l) => l.split(",").map((s) => s.trim()));
}

function stamp(ns) {
  const t = BigInt(ns);
  return { sec: Number(t / 1000000000n), nanosec: Number(t % 1000000000n) };
}

function header(ns, frame) {
  return { stamp: stamp(ns), frame_id: frame };
}

// ITU-R BT.601 luma in 8-bit integer weights, rounded; the tests expect exactly this.
function luma(r, g, b) {
  return (77 * r + 150 * g + 29 * b + 128) >> 8;
}

// Decoded PNG -> {width, height, rgb: Uint8Array (3 per pixel)}; grey sources replicated.
function readRgb(file) {
  const png = decodePng(fs.readFileSync(file));
  if (png.depth !== 8) throw new Error(`${file}: ${png.depth}-bit PNG, expected 8-bit`);
  const n = png.width * png.height;
  const rgb = new Uint8Array(n * 3);
  const c = png.channels;
  if (c !== 1 && c !== 3 && c !== 4) throw new Error(`${file}: ${c} channels`);
  for (let i = 0; i < n; ++i)
    for (let k = 0; k < 3; ++k) rgb[3 * i + k] = png.data[c * i + (c >= 3 ? k : 0)];
  return { width: png.width, height: png.height, rgb };
}

function grey(img) {
  const n = img.width * img.height;
  const out = new Uint8Array(n);
  for (let i = 0; i < n; ++i)
    out[i] = luma(img.rgb[3 * i], img.rgb[3 * i + 1], img.rgb[3 * i + 2]);
  return out;
}

// Raw sensor_msgs/Image data of `encoding` (row step = width * pixel size).
function rawPixels(img, encoding) {
  const { width: w, height: h, rgb } = img;
  switch (encoding) {
    case "rgb8":
      return { data: rgb, step: 3 * w };
    case "bgr8": {
      const out = new Uint8Array(rgb.length);
      for (let i = 0; i < w * h; ++i)
        for (let k = 0; k < 3; ++k) out[3 * i + k] = rgb[3 * i + 2 - k];
      return { data: out, step: 3 * w };
    }
    case "mono8":
      return { data: grey(img), step: w };
    case "mono16": {  // little endian (is_bigendian 0), v * 257 spans 0..65535
      const g = grey(img);
      const out = new Uint8Array(2 * w * h);
      for (let i = 0; i < w * h; ++i) {
        const v = g[i] * 257;
        out[2 * i] = v & 0xff;
        out[2 * i + 1] = v >> 8;
      }
      return { data: out, step: 2 * w };
    }
    case "bayer_rggb8": {  // row 0: R G R G ..., row 1: G B G B ...
      const out = new Uint8Array(w * h);
      for (let y = 0; y < h; ++y)
        for (let x = 0; x < w; ++x) {
          const k = y % 2 === 0 ? (x % 2 === 0 ? 0 : 1) : x % 2 === 0 ? 1 : 2;
          out[y * w + x] = rgb[3 * (y * w + x) + k];
        }
      return { data: out, step: w };
    }
    default:
      throw new Error(`unknown encoding ${encoding}`);
  }
}

// A sensor_msgs/CompressedImage body as image_transport's compressed plugin
// names it ("bgr8; png compressed bgr8"), encoded by fast-png / jpeg-js.
function compressedPixels(img, kind, encoding) {
  const { width, height } = img;
  const colour = encoding === "rgb8" || encoding === "bgr8";
  if (kind === "png") {
    if (encoding === "mono16") {
      const g = grey(img);
      const data = new Uint16Array(width * height);
      for (let i = 0; i < g.length; ++i) data[i] = g[i] * 257;
      return { format: "mono16; png compressed ", data: encodePng({ width, height, data, depth: 16, channels: 1 }) };
    }
    if (!colour && encoding !== "mono8") throw new Error(`png of ${encoding} is not written`);
    const data = colour ? img.rgb : grey(img);
    return {
      format: `${encoding}; png compressed ${colour ? "bgr8" : "mono8"}`,
      data: encodePng({ width, height, data, depth: 8, channels: colour ? 3 : 1 }),
    };
  }
  if (!colour && encoding !== "mono8") throw new Error(`jpeg of ${encoding} is not written`);
  const rgba = new Uint8Array(width * height * 4);
  const g = colour ? null : grey(img);
  for (let i = 0; i < width * height; ++i) {
    for (let k = 0; k < 3; ++k) rgba[4 * i + k] = colour ? img.rgb[3 * i + k] : g[i];
    rgba[4 * i + 3] = 255;
  }
  const encoded = jpeg.encode({ data: rgba, width, height }, 95);
  return { format: `${encoding}; jpeg compressed ${colour ? "bgr8" : "mono8"}`, data: encoded.data };
}

// Row-major 3x3 rotation -> unit quaternion {x, y, z, w} (Shepperd's method).
function quaternion(R) {
  const [a, b, c, d, e, f, g, h, i] = R;
  const tr = a + e + i;
  let q;
  if (tr > 0) {
    const s = 2 * Math.sqrt(1 + tr);
    q = { w: s / 4, x: (h - f) / s, y: (c - g) / s, z: (d - b) / s };
  } else if (a > e && a > i) {
    const s = 2 * Math.sqrt(1 + a - e - i);
    q = { w: (h - f) / s, x: s / 4, y: (b + d) / s, z: (c + g) / s };
  } else if (e > i) {
    const s = 2 * Math.sqrt(1 + e - a - i);
    q = { w: (c - g) / s, x: (b + d) / s, y: s / 4, z: (f + h) / s };
  } else {
    const s = 2 * Math.sqrt(1 + i - a - e);
    q = { w: (d - b) / s, x: (c + g) / s, y: (f + h) / s, z: s / 4 };
  }
  return q;
}

// parent_from_child of Kalibr's T_cam_imu (cam_from_imu): imu_from_cam.
function imuFromCam(T) {
  const R = [T[0][0], T[0][1], T[0][2], T[1][0], T[1][1], T[1][2], T[2][0], T[2][1], T[2][2]];
  const t = [T[0][3], T[1][3], T[2][3]];
  const Rt = [R[0], R[3], R[6], R[1], R[4], R[7], R[2], R[5], R[8]];
  const p = [0, 1, 2].map((r) => -(Rt[3 * r] * t[0] + Rt[3 * r + 1] * t[1] + Rt[3 * r + 2] * t[2]));
  return { translation: { x: p[0], y: p[1], z: p[2] }, rotation: quaternion(Rt) };
}

// sensor_msgs/CameraInfo of a Kalibr camera (unrectified: R = I, P = [K | 0]).
function cameraInfo(cam, ns, frame) {
  if (cam.camera_model !== "pinhole")
    throw new Error(`camera model ${cam.camera_model} has no sensor_msgs/CameraInfo form`);
  const [fu, fv, cu, cv] = cam.intrinsics;
  const dist = cam.distortion_coeffs ?? [];
  let model, d;
  if (cam.distortion_model === "radtan") [model, d] = ["plumb_bob", [...dist, 0].slice(0, 5)];
  else if (cam.distortion_model === "equidistant") [model, d] = ["equidistant", dist.slice(0, 4)];
  else if (cam.distortion_model === "none") [model, d] = ["plumb_bob", [0, 0, 0, 0, 0]];
  else throw new Error(`distortion model ${cam.distortion_model} has no CameraInfo form`);
  return {
    header: header(ns, frame),
    height: cam.resolution[1],
    width: cam.resolution[0],
    distortion_model: model,
    d,
    k: [fu, 0, cu, 0, fv, cv, 0, 0, 1],
    r: [1, 0, 0, 0, 1, 0, 0, 0, 1],
    p: [fu, 0, cu, 0, 0, fv, cv, 0, 0, 0, 1, 0],
    binning_x: 0,
    binning_y: 0,
    roi: { x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false },
  };
}

function poseOf(row) {
  const [px, py, pz, qw, qx, qy, qz] = row.slice(1, 8).map(Number);
  return { position: { x: px, y: py, z: pz }, orientation: { x: qx, y: qy, z: qz, w: qw } };
}

// Every message of the flight, sorted by stamp: {topic, type, ns (BigInt), make()}.
// `image`: "raw" | "png" | "jpeg"; `encoding`: one of kEncodings.
export function flightMessages(root, { image = "raw", encoding = "rgb8", odom = "" } = {}) {
  if (!kEncodings.includes(encoding)) throw new Error(`--encoding ${encoding}: one of ${kEncodings}`);
  if (!["raw", "png", "jpeg"].includes(image)) throw new Error(`--image ${image}: raw, png or jpeg`);
  const chain = YAML.parse(fs.readFileSync(path.join(root, "camchain.yaml"), "utf8"));
  const events = [];
  const add = (topic, type, ns, make) => events.push({ topic, type, ns: BigInt(ns), make });
  const imageType = image === "raw" ? "sensor_msgs/msg/Image" : "sensor_msgs/msg/CompressedImage";
  for (const cam of ["cam0", "cam1"]) {
    const dir = path.join(root, "mav0", cam);
    const topic = image === "raw" ? `/${cam}/image_raw` : `/${cam}/image_raw/compressed`;
    for (const [ns, file] of readCsv(path.join(dir, "data.csv"))) {
      add(`/${cam}/camera_info`, "sensor_msgs/msg/CameraInfo", ns, () => cameraInfo(chain[cam], ns, cam));
      add(topic, imageType, ns, () => {
        const img = readRgb(path.join(dir, "data", file));
        if (image !== "raw")
          return { header: header(ns, cam), ...compressedPixels(img, image, encoding) };
        const { data, step } = rawPixels(img, encoding);
        return { header: header(ns, cam), height: img.height, width: img.width, encoding, is_bigendian: 0, step, data };
      });
    }
  }
  const zeros9 = new Array(9).fill(0);
  for (const row of readCsv(path.join(root, "mav0", "imu0", "data.csv"))) {
    const [wx, wy, wz, ax, ay, az] = row.slice(1, 7).map(Number);
    add("/imu0", "sensor_msgs/msg/Imu", row[0], () => ({
      header: header(row[0], "imu"),
      orientation: { x: 0, y: 0, z: 0, w: 1 },
      orientation_covariance: [-1, 0, 0, 0, 0, 0, 0, 0, 0],  // REP 145: no orientation
      angular_velocity: { x: wx, y: wy, z: wz },
      angular_velocity_covariance: zeros9,
      linear_acceleration: { x: ax, y: ay, z: az },
      linear_acceleration_covariance: zeros9,
    }));
  }
  for (const row of readCsv(path.join(root, "poses.csv")))
    add("/laser/pose", "geometry_msgs/msg/PoseStamped", row[0], () => ({
      header: header(row[0], "world"),
      pose: poseOf(row),
    }));
  const sources = path.join(root, "sources");
  const odomFile =
    odom ||
    (fs.existsSync(sources) &&
      fs.readdirSync(sources).filter((f) => f.endsWith(".csv")).sort().map((f) => path.join(sources, f))[0]) ||
    path.join(root, "poses.csv");
  const zeros36 = new Array(36).fill(0);
  for (const row of readCsv(odomFile))
    add("/filter/odom", "nav_msgs/msg/Odometry", row[0], () => ({
      header: header(row[0], "world"),
      child_frame_id: "imu",
      pose: { pose: poseOf(row), covariance: zeros36 },
      twist: { twist: { linear: { x: 0, y: 0, z: 0 }, angular: { x: 0, y: 0, z: 0 } }, covariance: zeros36 },
    }));
  events.sort((a, b) => (a.ns < b.ns ? -1 : a.ns > b.ns ? 1 : 0));
  const first = events[0].ns;
  events.unshift({
    topic: "/tf_static",
    type: "tf2_msgs/msg/TFMessage",
    ns: first,
    make: () => ({
      transforms: ["cam0", "cam1"].map((cam) => ({
        header: header(first, "imu"),
        child_frame_id: cam,
        transform: imuFromCam(chain[cam].T_cam_imu),
      })),
    }),
  });
  return { events, odomFile };
}
