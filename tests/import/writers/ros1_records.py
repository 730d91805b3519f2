"""The records of a ROS 1 bag, format 2.0 (http://wiki.ros.org/Bags/Format/2.0), to
damage a bag the way a recorder that lost power leaves it.

rosbag writes the bag header record when it opens a bag (index_pos, conn_count and
chunk_count 0) and rewrites it when it closes the bag, after appending the index
section (connection records, then chunk info records) at index_pos. Before the
close the file holds the header as first written, then chunks, each followed by
its index data records. rosbag's reader has no API for record offsets, hence
this walk over the records.
"""

import os
import struct

VERSION_LINE = b"#ROSBAG V2.0\n"
OP_MSG_DATA, OP_FILE_HEADER, OP_INDEX_DATA, OP_CHUNK, OP_CHUNK_INFO, OP_CONNECTION = (
    0x02, 0x03, 0x04, 0x05, 0x06, 0x07)


class Record:
    """One record at `pos`: its header fields {name: (value bytes, file offset of value)}."""

    def __init__(self, buf, pos):
        (header_len,) = struct.unpack_from("<i", buf, pos)
        self.pos = pos
        self.fields = {}
        at, end = pos + 4, pos + 4 + header_len
        while at < end:
            (n,) = struct.unpack_from("<i", buf, at)
            name, _, value = bytes(buf[at + 4:at + 4 + n]).partition(b"=")
            self.fields[name.decode()] = (value, at + 4 + len(name) + 1)
            at += 4 + n
        (self.data_len,) = struct.unpack_from("<i", buf, end)
        self.data_pos = end + 4
        self.end = self.data_pos + self.data_len
        self.op = self.fields["op"][0][0]

    def u32(self, name):
        return struct.unpack("<I", self.fields[name][0])[0]


def records(buf, pos, end):
    while pos < end:
        r = Record(buf, pos)
        yield r
        pos = r.end


def _read(path):
    with open(path, "rb") as f:
        buf = f.read()
    if not buf.startswith(VERSION_LINE):
        raise ValueError(f"{path}: not a ROS bag 2.0")
    header = Record(buf, len(VERSION_LINE))
    if header.op != OP_FILE_HEADER:
        raise ValueError(f"{path}: the first record is not the bag header")
    return buf, header


def _layout(buf, header):
    """Chunks [(chunk record, [index data records])], connection id -> topic."""
    (index_pos,) = struct.unpack("<Q", header.fields["index_pos"][0])
    topics = {}
    for r in records(buf, index_pos, len(buf)):
        if r.op == OP_CONNECTION:
            topics[r.u32("conn")] = r.fields["topic"][0].decode()
    chunks = []
    for r in records(buf, header.end, index_pos):
        if r.op == OP_CHUNK:
            chunks.append((r, []))
        elif r.op == OP_INDEX_DATA:
            chunks[-1][1].append(r)
    return index_pos, chunks, topics


def _count(chunks, topics):
    """Messages of each topic in `chunks`, from their index data records."""
    counts = {}
    for _, index in chunks:
        for r in index:
            t = topics[r.u32("conn")]
            counts[t] = counts.get(t, 0) + r.u32("count")
    return counts


def _cut(path, buf, header, at):
    """Truncates to `at` bytes and resets the header as rosbag wrote it at open."""
    patched = bytearray(buf[:at])
    for name, size in (("index_pos", 8), ("conn_count", 4), ("chunk_count", 4)):
        value, offset = header.fields[name]
        if len(value) != size:
            raise ValueError(f"{path}: header field {name} of {len(value)} bytes")
        patched[offset:offset + size] = bytes(size)
    with open(path, "wb") as f:
        f.write(patched)


def drop_index(path):
    """Cuts the index section off (and zeroes the header): every chunk stays whole."""
    buf, header = _read(path)
    index_pos, chunks, topics = _layout(buf, header)
    _cut(path, buf, header, index_pos)
    return {"cut_at": index_pos, "bytes_before": len(buf), "chunks": len(chunks),
            "messages": _count(chunks, topics)}


def truncate(path, fraction):
    """Cuts inside the data of the chunk at `fraction` of the chunks' bytes (and zeroes the header)."""
    buf, header = _read(path)
    index_pos, chunks, topics = _layout(buf, header)
    target = header.end + int(fraction * (index_pos - header.end))
    i = next((k for k, (c, idx) in enumerate(chunks)
              if target < (idx[-1].end if idx else c.end)), len(chunks) - 1)
    chunk = chunks[i][0]
    if not chunk.data_pos < target < chunk.end:
        target = chunk.data_pos + chunk.data_len // 2
    compression = chunk.fields["compression"][0].decode()
    before_chunk = _count(chunks[:i], topics)
    before_cut = dict(before_chunk)
    if compression == "none":  # whole message data records before the cut are readable
        for r in records(buf, chunk.data_pos, target):
            if r.end > target:
                break
            if r.op == OP_MSG_DATA:
                t = topics[r.u32("conn")]
                before_cut[t] = before_cut.get(t, 0) + 1
    _cut(path, buf, header, target)
    return {"cut_at": target, "bytes_before": len(buf), "chunk": i, "chunk_pos": chunk.pos,
            "chunk_compression": compression, "messages_before_chunk": before_chunk,
            "messages_before_cut": before_cut}
