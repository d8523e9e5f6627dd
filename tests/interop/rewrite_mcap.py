#!/usr/bin/env python3
"""Re-write an MCAP log with the Python `mcap` writer, as a user re-saving or converting a log
with the other MCAP tools would.

    rewrite_mcap.py IN OUT --compression none|zstd|lz4 [--chunk-size BYTES]

Every schema, channel, message (in file order, with its sequence, log and publish time and
bytes) and metadata record of IN is written to OUT; chunks compressed as asked (the Python
writer's default is zstd, 1 MiB chunks), chunk CRCs on. IN is read front to back with its CRCs
checked. Prints {"messages": n, "metadata": n, "chunks": n} on stdout.
"""
import argparse
import json

from mcap.records import Channel, Chunk, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

COMPRESSION = {"none": CompressionType.NONE, "zstd": CompressionType.ZSTD,
               "lz4": CompressionType.LZ4}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--compression", choices=sorted(COMPRESSION), required=True)
    ap.add_argument("--chunk-size", type=int, default=1024 * 1024)
    a = ap.parse_args()
    schemas, channels = {0: 0}, {}
    counts = {"messages": 0, "metadata": 0, "chunks": 0}
    with open(a.input, "rb") as f, open(a.output, "wb") as out:
        w = Writer(out, chunk_size=a.chunk_size, compression=COMPRESSION[a.compression])
        w.start(profile="", library="python mcap rewrite_mcap.py")
        for r in StreamReader(f, validate_crcs=True).records:
            if isinstance(r, Schema) and r.id not in schemas:
                schemas[r.id] = w.register_schema(r.name, r.encoding, r.data)
            elif isinstance(r, Channel) and r.id not in channels:
                channels[r.id] = w.register_channel(
                    r.topic, r.message_encoding, schemas[r.schema_id], dict(r.metadata))
            elif isinstance(r, Message):
                w.add_message(channels[r.channel_id], r.log_time, r.data, r.publish_time,
                              r.sequence)
                counts["messages"] += 1
            elif isinstance(r, Metadata):
                w.add_metadata(r.name, dict(r.metadata))
                counts["metadata"] += 1
        w.finish()
    with open(a.output, "rb") as f:
        counts["chunks"] = sum(isinstance(r, Chunk)
                               for r in StreamReader(f, emit_chunks=True).records)
    print(json.dumps(counts))


if __name__ == "__main__":
    main()
