"""A flue flight folder (EuRoC layout, io/dataset.h) for the Python test writers.

The same topics as flight.mjs writes for ROS 2: the images of cam0 and cam1 (raw
in one of ENCODINGS, or PNG / JPEG CompressedImage bodies), their calibration
from camchain.yaml, the IMU rows, poses.csv and a second trajectory, and the
camera-IMU extrinsics, each as plain Python values for a writer to put into its
own message classes. Conversions match flight.mjs byte for byte (the tests
expect exactly them).
"""

import csv
import glob
import io
import os

import numpy as np
import yaml
from PIL import Image

ENCODINGS = ("mono8", "rgb8", "bgr8", "bayer_rggb8", "mono16")
IMAGE_KINDS = ("raw", "png", "jpeg")


def read_csv(path):
    """Rows of a EuRoC CSV ('#' header lines skipped), each a list of strings."""
    with open(path, newline="") as f:
        return [[c.strip() for c in row] for row in csv.reader(f)
                if row and not row[0].lstrip().startswith("#")]


def luma(rgb):
    """ITU-R BT.601 luma in 8-bit integer weights, rounded (as flight.mjs)."""
    r, g, b = (rgb[..., k].astype(np.uint32) for k in range(3))
    return ((77 * r + 150 * g + 29 * b + 128) >> 8).astype(np.uint8)


def read_rgb(path):
    with Image.open(path) as im:
        if im.mode not in ("L", "RGB", "RGBA"):
            raise ValueError(f"{path}: PNG mode {im.mode}, expected 8-bit grey or colour")
        return np.asarray(im.convert("RGB"))


def raw_image(rgb, encoding):
    """(data bytes, step) of a sensor_msgs/Image of `encoding`."""
    h, w, _ = rgb.shape
    if encoding == "rgb8":
        return rgb.tobytes(), 3 * w
    if encoding == "bgr8":
        return rgb[..., ::-1].tobytes(), 3 * w
    if encoding == "mono8":
        return luma(rgb).tobytes(), w
    if encoding == "mono16":  # little endian (is_bigendian 0), v * 257 spans 0..65535
        return (luma(rgb).astype("<u2") * 257).tobytes(), 2 * w
    if encoding == "bayer_rggb8":  # row 0: R G R G ..., row 1: G B G B ...
        mosaic = np.empty((h, w), np.uint8)
        mosaic[0::2, 0::2] = rgb[0::2, 0::2, 0]
        mosaic[0::2, 1::2] = rgb[0::2, 1::2, 1]
        mosaic[1::2, 0::2] = rgb[1::2, 0::2, 1]
        mosaic[1::2, 1::2] = rgb[1::2, 1::2, 2]
        return mosaic.tobytes(), w
    raise ValueError(f"unknown encoding {encoding}")


def compressed_image(rgb, kind, encoding):
    """(format, data) of a sensor_msgs/CompressedImage as image_transport names it."""
    colour = encoding in ("rgb8", "bgr8")
    out = io.BytesIO()
    if kind == "png" and encoding == "mono16":
        Image.fromarray(luma(rgb).astype(np.uint16) * 257, "I;16").save(out, "PNG")
        return "mono16; png compressed ", out.getvalue()
    if not colour and encoding != "mono8":
        raise ValueError(f"{kind} of {encoding} is not written")
    pixels = Image.fromarray(rgb if colour else luma(rgb))
    if kind == "png":
        pixels.save(out, "PNG")
    else:
        pixels.save(out, "JPEG", quality=95)
    return f"{encoding}; {kind} compressed {'bgr8' if colour else 'mono8'}", out.getvalue()


def camera_info(cam):
    """sensor_msgs/CameraInfo fields of a Kalibr camera (unrectified: R = I, P = [K | 0])."""
    if cam["camera_model"] != "pinhole":
        raise ValueError(f"camera model {cam['camera_model']} has no CameraInfo form")
    fu, fv, cu, cv = cam["intrinsics"]
    d = list(cam.get("distortion_coeffs", []))
    model = cam["distortion_model"]
    if model == "radtan":
        model, d = "plumb_bob", (d + [0.0] * 5)[:5]
    elif model == "equidistant":
        d = d[:4]
    elif model == "none":
        model, d = "plumb_bob", [0.0] * 5
    else:
        raise ValueError(f"distortion model {model} has no CameraInfo form")
    return {"width": cam["resolution"][0], "height": cam["resolution"][1],
            "distortion_model": model, "d": [float(x) for x in d],
            "k": [fu, 0, cu, 0, fv, cv, 0, 0, 1], "r": [1, 0, 0, 0, 1, 0, 0, 0, 1],
            "p": [fu, 0, cu, 0, 0, fv, cv, 0, 0, 0, 1, 0]}


def quaternion(R):
    """Row-major 3x3 rotation -> (x, y, z, w) (Shepperd's method, as flight.mjs)."""
    a, b, c, d, e, f, g, h, i = R.ravel()
    tr = a + e + i
    if tr > 0:
        s = 2 * np.sqrt(1 + tr)
        return ((h - f) / s, (c - g) / s, (d - b) / s, s / 4)
    if a > e and a > i:
        s = 2 * np.sqrt(1 + a - e - i)
        return (s / 4, (b + d) / s, (c + g) / s, (h - f) / s)
    if e > i:
        s = 2 * np.sqrt(1 + e - a - i)
        return ((b + d) / s, s / 4, (f + h) / s, (c - g) / s)
    s = 2 * np.sqrt(1 + i - a - e)
    return ((c + g) / s, (f + h) / s, s / 4, (d - b) / s)


def imu_from_cam(T_cam_imu):
    """(translation xyz, quaternion xyzw) of parent imu <- child cam, Kalibr's T_cam_imu inverted."""
    T = np.asarray(T_cam_imu, float)
    Rt = T[:3, :3].T
    return tuple(-Rt @ T[:3, 3]), quaternion(Rt)


class Flight:
    """The flight at `root`; `odom` the CSV of /filter/odom (empty: sources/*.csv, else poses.csv)."""

    def __init__(self, root, odom=""):
        self.root = root
        with open(os.path.join(root, "camchain.yaml")) as f:
            self.chain = yaml.safe_load(f)
        sources = sorted(glob.glob(os.path.join(root, "sources", "*.csv")))
        self.odom_file = odom or (sources[0] if sources else os.path.join(root, "poses.csv"))

    def frames(self, cam):
        """(t_ns, path) of every image of `cam`."""
        d = os.path.join(self.root, "mav0", cam)
        return [(int(r[0]), os.path.join(d, "data", r[1])) for r in read_csv(os.path.join(d, "data.csv"))]

    def imu(self):
        """(t_ns, (wx, wy, wz), (ax, ay, az)) rows."""
        rows = read_csv(os.path.join(self.root, "mav0", "imu0", "data.csv"))
        return [(int(r[0]), tuple(map(float, r[1:4])), tuple(map(float, r[4:7]))) for r in rows]

    @staticmethod
    def poses(path):
        """(t_ns, (px, py, pz), (qx, qy, qz, qw)) of a EuRoC pose CSV."""
        out = []
        for r in read_csv(path):
            px, py, pz, qw, qx, qy, qz = map(float, r[1:8])
            out.append((int(r[0]), (px, py, pz), (qx, qy, qz, qw)))
        return out
