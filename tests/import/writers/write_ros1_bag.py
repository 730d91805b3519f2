#!/usr/bin/python3
"""Writes a flue flight folder as a ROS 1 bag (format 2.0) with Debian's rosbag.

  write_ros1_bag.py FLIGHT OUT.bag [--compression none|bz2|lz4] [--image raw|png|jpeg]
      [--encoding mono8|rgb8|bgr8|bayer_rggb8|mono16] [--odom CSV] [--chunk-size BYTES]
      [--truncate-at FRACTION | --no-index]

Topics: /cam0/image_raw, /cam1/image_raw (sensor_msgs/Image; .../compressed with
--image png|jpeg), /cam0/camera_info, /cam1/camera_info, /imu0, /laser/pose
(geometry_msgs/PoseStamped, poses.csv), /filter/odom (nav_msgs/Odometry, --odom or
the first sources/*.csv or poses.csv), /tf_static (tf2_msgs/TFMessage, imu -> cam0,
cam1 from camchain.yaml, latched), each message at its header stamp.

--truncate-at and --no-index leave the bag as a recorder that lost power leaves
it (http://wiki.ros.org/Bags/Format/2.0): the bag header record as written when
the bag was opened (index_pos, conn_count and chunk_count 0) and no index section
(connection and chunk info records) at the end. --no-index cuts right after the
last chunk and its index data records; --truncate-at cuts inside the chunk at
FRACTION of the chunks' bytes. Both print one JSON line on stdout saying where
the cut is and how many messages of each topic lie wholly before it.
"""

import argparse
import json
import os
import struct
import sys

import genpy
import rosbag
from geometry_msgs.msg import PoseStamped, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, Imu
from std_msgs.msg import Header
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import flight_frames  # noqa: E402
import ros1_records  # noqa: E402


def stamp(ns):
    return genpy.Time(ns // 1_000_000_000, ns % 1_000_000_000)


def header(ns, frame, seq=0):
    return Header(seq=seq, stamp=stamp(ns), frame_id=frame)


def image_message(ns, cam, path, args, seq):
    rgb = flight_frames.read_rgb(path)
    if args.image == "raw":
        data, step = flight_frames.raw_image(rgb, args.encoding)
        return Image(header=header(ns, cam, seq), height=rgb.shape[0], width=rgb.shape[1],
                     encoding=args.encoding, is_bigendian=0, step=step, data=data)
    fmt, data = flight_frames.compressed_image(rgb, args.image, args.encoding)
    return CompressedImage(header=header(ns, cam, seq), format=fmt, data=data)


def camera_info_message(ns, cam, info, seq):
    m = CameraInfo(header=header(ns, cam, seq), width=info["width"], height=info["height"],
                   distortion_model=info["distortion_model"])
    m.D, m.K, m.R, m.P = info["d"], info["k"], info["r"], info["p"]
    return m


def events(flight, args):
    """(t_ns, order, topic, make) of every message; `make` builds it when written."""
    out = []
    suffix = "" if args.image == "raw" else "/compressed"
    for order, cam in enumerate(("cam0", "cam1")):
        info = flight_frames.camera_info(flight.chain[cam])
        for seq, (ns, path) in enumerate(flight.frames(cam)):
            out.append((ns, 2 * order, f"/{cam}/camera_info",
                        lambda ns=ns, cam=cam, info=info, seq=seq: camera_info_message(ns, cam, info, seq)))
            out.append((ns, 2 * order + 1, f"/{cam}/image_raw{suffix}",
                        lambda ns=ns, cam=cam, p=path, seq=seq: image_message(ns, cam, p, args, seq)))
    for seq, (ns, w, a) in enumerate(flight.imu()):
        def imu(ns=ns, w=w, a=a, seq=seq):
            m = Imu(header=header(ns, "imu", seq))
            m.orientation.w = 1.0
            m.orientation_covariance[0] = -1.0  # REP 145: no orientation estimate
            m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = w
            m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = a
            return m
        out.append((ns, 4, "/imu0", imu))
    for seq, (ns, p, q) in enumerate(flight.poses(os.path.join(flight.root, "poses.csv"))):
        def pose(ns=ns, p=p, q=q, seq=seq):
            m = PoseStamped(header=header(ns, "world", seq))
            m.pose.position.x, m.pose.position.y, m.pose.position.z = p
            m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = q
            return m
        out.append((ns, 5, "/laser/pose", pose))
    for seq, (ns, p, q) in enumerate(flight.poses(flight.odom_file)):
        def odom(ns=ns, p=p, q=q, seq=seq):
            m = Odometry(header=header(ns, "world", seq), child_frame_id="imu")
            m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = p
            o = m.pose.pose.orientation
            o.x, o.y, o.z, o.w = q
            return m
        out.append((ns, 6, "/filter/odom", odom))
    out.sort(key=lambda e: (e[0], e[1]))
    return out


def tf_static(flight, ns):
    transforms = []
    for cam in ("cam0", "cam1"):
        t, q = flight_frames.imu_from_cam(flight.chain[cam]["T_cam_imu"])
        m = TransformStamped(header=header(ns, "imu"), child_frame_id=cam)
        m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = t
        r = m.transform.rotation
        r.x, r.y, r.z, r.w = q
        transforms.append(m)
    return TFMessage(transforms=transforms)


def write_bag(args):
    flight = flight_frames.Flight(args.flight, args.odom)
    todo = events(flight, args)
    counts = {}
    with rosbag.Bag(args.out, "w", compression=args.compression,
                    chunk_threshold=args.chunk_size) as bag:
        first = todo[0][0]
        latched = {"latching": "1", "callerid": "/static_transform_publisher"}
        tf = tf_static(flight, first)
        bag.write("/tf_static", tf, stamp(first), connection_header=dict(
            latched, topic="/tf_static", type=tf._type, md5sum=tf._md5sum,
            message_definition=tf._full_text))
        counts["/tf_static"] = 1
        for ns, _, topic, make in todo:
            bag.write(topic, make(), stamp(ns))
            counts[topic] = counts.get(topic, 0) + 1
    return counts


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("flight")
    p.add_argument("out")
    p.add_argument("--compression", choices=("none", "bz2", "lz4"), default="none")
    p.add_argument("--image", choices=flight_frames.IMAGE_KINDS, default="raw")
    p.add_argument("--encoding", choices=flight_frames.ENCODINGS, default="rgb8")
    p.add_argument("--odom", default="", help="EuRoC pose CSV of /filter/odom")
    p.add_argument("--chunk-size", type=int, default=768 * 1024, help="rosbag's chunk_threshold")
    cut = p.add_mutually_exclusive_group()
    cut.add_argument("--truncate-at", type=float, metavar="FRACTION",
                     help="cut inside the chunk at this fraction (0, 1) of the chunks' bytes")
    cut.add_argument("--no-index", action="store_true", help="drop the index section")
    args = p.parse_args()
    if args.truncate_at is not None and not 0 < args.truncate_at < 1:
        p.error("--truncate-at wants a fraction in (0, 1)")
    try:
        counts = write_bag(args)
        report = None
        if args.no_index:
            report = ros1_records.drop_index(args.out)
        elif args.truncate_at is not None:
            report = ros1_records.truncate(args.out, args.truncate_at)
    except (OSError, ValueError, KeyError) as e:
        print(f"write_ros1_bag.py: {e}", file=sys.stderr)
        return 2
    if report is not None:
        print(json.dumps(report))
    else:
        topics = ", ".join(f"{t} {n}" for t, n in counts.items())
        print(f"wrote {args.out}: {sum(counts.values())} messages ({topics})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
