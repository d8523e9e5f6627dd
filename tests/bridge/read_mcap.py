#!/usr/bin/env python3
"""Read a vbs-bridge MCAP log with the Python `mcap` package and print a JSON summary.

    read_mcap.py FILE [--non-seeking]

--non-seeking reads the file front to back (NonSeekingReader, log_time_order=False), as one
must for a recording killed before it wrote its summary: every message up to the damage is
returned, and "error" says what stopped the reading.

Output: {"topics": {topic: count}, "fields": {topic: [keys]}, "metadata": {name: {k: v}},
"attitude_ms": [...], "commands": [...], "events": [...], "raw_rx_bytes": n,
"signed": {topic: [true count, false count]}, "error": null | text}
"""
import json
import sys

from mcap.reader import NonSeekingReader, make_reader


def main():
    path = sys.argv[1]
    non_seeking = "--non-seeking" in sys.argv[2:]
    out = {"topics": {}, "fields": {}, "metadata": {}, "attitude_ms": [], "commands": [],
           "events": [], "raw_rx_bytes": 0, "signed": {}, "error": None}
    with open(path, "rb") as f:
        if non_seeking:
            reader = NonSeekingReader(f, validate_crcs=True)
            messages = reader.iter_messages(log_time_order=False)
        else:
            reader = make_reader(f)
            messages = reader.iter_messages()
        try:
            for _schema, channel, message in messages:
                topic = channel.topic
                out["topics"][topic] = out["topics"].get(topic, 0) + 1
                if topic == "/mavlink/raw":
                    out["raw_rx_bytes"] += len(message.data)
                if channel.message_encoding != "json":
                    continue
                d = json.loads(message.data)
                keys = set(out["fields"].get(topic, [])) | set(d.keys())
                out["fields"][topic] = sorted(keys)
                if "signed" in d:
                    s = out["signed"].setdefault(topic, [0, 0])
                    s[0 if d["signed"] else 1] += 1
                if topic == "/vbs/attitude":
                    out["attitude_ms"].append(d["time_boot_ms"])
                elif topic == "/vbs/command":
                    out["commands"].append(d)
                elif topic == "/vbs/event":
                    out["events"].append(d["text"])
        except Exception as e:  # a cut file ends in an error: report it, keep what was read
            out["error"] = f"{type(e).__name__}: {e}"
        if not non_seeking:
            for m in reader.iter_metadata():
                out["metadata"][m.name] = dict(m.metadata)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
