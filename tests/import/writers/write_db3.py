#!/usr/bin/python3
"""Writes a flue flight folder as a rosbag2 SQLite3 bag (a folder: NAME_0.db3 + metadata.yaml).

  write_db3.py FLIGHT OUT_DIR [--distro jazzy|humble] [--image raw|png|jpeg]
      [--encoding mono8|rgb8|bgr8|bayer_rggb8|mono16] [--odom CSV]

The tables and metadata follow rosbag2's sqlite3 storage plugin as ros2 bag record
leaves them (ros2/rosbag2: rosbag2_storage_sqlite3/src/.../sqlite_storage.cpp,
rosbag2_storage/include/rosbag2_storage/yaml.hpp):
  jazzy:  schema version 4 (tables schema, metadata, topics with type_description_hash,
          message_definitions with the ros2msg text, messages), metadata version 8;
  humble: schema version 3 (no type_description_hash, no message_definitions),
          metadata version 5.
Type description hashes (RIHS01) are left empty, as rosbag2 stores them when it does
not know them. The messages' CDR bytes (XCDR1 little endian, header 00 01 00 00)
come from @foxglove/rosmsg2-serialization through cdr_stream.mjs; the topics are
those of write_mcap.mjs.
"""

import argparse
import json
import os
import sqlite3
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DISTROS = {"jazzy": (4, 8), "humble": (3, 5)}  # db schema version, metadata version

TABLES = {
    3: [
        "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);",
        "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,"
        "metadata TEXT NOT NULL);",
        "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
        "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);",
        "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,"
        "timestamp INTEGER NOT NULL, data BLOB NOT NULL);",
        "CREATE INDEX timestamp_idx ON messages (timestamp ASC);",
    ],
    4: [
        "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);",
        "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,"
        "metadata TEXT NOT NULL);",
        "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
        "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL,"
        "type_description_hash TEXT NOT NULL);",
        "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,"
        "encoding TEXT NOT NULL,encoded_message_definition TEXT NOT NULL,"
        "type_description_hash TEXT NOT NULL);",
        "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,"
        "timestamp INTEGER NOT NULL, data BLOB NOT NULL);",
        "CREATE INDEX timestamp_idx ON messages (timestamp ASC);",
    ],
}


def read_stream(stream):
    """(topics, iterator of (topic, ns, bytes)) from cdr_stream.mjs."""
    topics = json.loads(stream.readline())["topics"]

    def messages():
        while line := stream.readline():
            m = json.loads(line)
            data = stream.read(m["size"])
            if len(data) != m["size"]:
                raise ValueError(f"cdr_stream.mjs ended inside a message of {m['topic']}")
            yield m["topic"], int(m["ns"]), data
    return topics, messages()


def metadata_yaml(version, distro, db_name, topics, counts, start, end):
    """BagMetadata as yaml-cpp emits rosbag2's convert<BagMetadata> (key order kept)."""
    total = sum(counts.values())
    lines = [f"version: {version}", "storage_identifier: sqlite3",
             "duration:", f"  nanoseconds: {end - start}",
             "starting_time:", f"  nanoseconds_since_epoch: {start}",
             f"message_count: {total}", "topics_with_message_count:"]
    for t in topics:
        lines += ["  - topic_metadata:", f"      name: {t['name']}", f"      type: {t['type']}",
                  "      serialization_format: cdr",
                  f"      offered_qos_profiles: {json.dumps(t['qos'])}"]
        if version >= 7:
            lines.append('      type_description_hash: ""')
        lines.append(f"    message_count: {counts[t['name']]}")
    lines += ['compression_format: ""', 'compression_mode: ""',
              "relative_file_paths:", f"  - {db_name}", "files:", f"  - path: {db_name}",
              "    starting_time:", f"      nanoseconds_since_epoch: {start}",
              "    duration:", f"      nanoseconds: {end - start}",
              f"    message_count: {total}"]
    if version >= 6:
        lines.append("custom_data: ~")
    if version >= 8:
        lines.append(f"ros_distro: {distro}")
    return "\n".join(lines)


def write_db3(args, stream):
    schema, version = DISTROS[args.distro]
    name = os.path.basename(os.path.normpath(args.out_dir))
    db_name = f"{name}_0.db3"
    os.makedirs(args.out_dir, exist_ok=False)
    db = sqlite3.connect(os.path.join(args.out_dir, db_name))
    for statement in TABLES[schema]:
        db.execute(statement)
    db.execute("INSERT INTO schema (schema_version, ros_distro) VALUES (?, ?)",
               (schema, args.distro))
    topics, messages = read_stream(stream)
    ids = {}
    for t in topics:
        if schema >= 4:
            db.execute("INSERT INTO topics(name, type, serialization_format, offered_qos_profiles,"
                       " type_description_hash) VALUES (?, ?, ?, ?, ?)",
                       (t["name"], t["type"], "cdr", t["qos"], ""))
        else:
            db.execute("INSERT INTO topics(name, type, serialization_format, offered_qos_profiles)"
                       " VALUES (?, ?, ?, ?)", (t["name"], t["type"], "cdr", t["qos"]))
        ids[t["name"]] = db.execute("SELECT last_insert_rowid()").fetchone()[0]
    if schema >= 4:
        seen = set()
        for t in topics:
            if t["type"] not in seen:
                seen.add(t["type"])
                db.execute("INSERT INTO message_definitions (topic_type, encoding,"
                           " encoded_message_definition, type_description_hash)"
                           " VALUES (?, ?, ?, ?)", (t["type"], "ros2msg", t["definition"], ""))
    counts = {t["name"]: 0 for t in topics}
    start = end = None
    for topic, ns, data in messages:
        db.execute("INSERT INTO messages (timestamp, topic_id, data) VALUES (?, ?, ?);",
                   (ns, ids[topic], data))
        counts[topic] += 1
        start = ns if start is None else min(start, ns)
        end = ns if end is None else max(end, ns)
    text = metadata_yaml(version, args.distro, db_name, topics, counts, start, end)
    db.execute("INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?)", (version, text))
    db.commit()
    db.close()
    indented = "\n".join("  " + line for line in text.split("\n"))
    with open(os.path.join(args.out_dir, "metadata.yaml"), "w") as f:
        f.write("rosbag2_bagfile_information:\n" + indented)
    return counts


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("flight")
    p.add_argument("out_dir")
    p.add_argument("--distro", choices=sorted(DISTROS), default="jazzy")
    p.add_argument("--image", choices=("raw", "png", "jpeg"), default="raw")
    p.add_argument("--encoding", default="rgb8")
    p.add_argument("--odom", default="")
    args = p.parse_args()
    cmd = ["node", os.path.join(HERE, "cdr_stream.mjs"), args.flight, "--image", args.image,
           "--encoding", args.encoding] + (["--odom", args.odom] if args.odom else [])
    try:
        with subprocess.Popen(cmd, stdout=subprocess.PIPE) as node:
            counts = write_db3(args, node.stdout)
        if node.returncode != 0:
            raise ValueError(f"cdr_stream.mjs exited {node.returncode}")
    except (OSError, ValueError, sqlite3.Error) as e:
        print(f"write_db3.py: {e}", file=sys.stderr)
        return 2
    topics = ", ".join(f"{t} {n}" for t, n in counts.items())
    print(f"wrote {args.out_dir}: {sum(counts.values())} messages ({topics})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
