// Reads an MCAP file with Foxglove's own TypeScript reader, @mcap/core (what Foxglove's app
// uses), twice: front to back with McapStreamReader (chunk CRCs checked) and through the
// summary with McapIndexedReader (chunk CRCs checked). Prints one JSON object:
//
//   {"stream": {"topics": {topic: count}, "fields": {topic: [keys]}, "metadata": {name: {k: v}},
//               "compressions": [..], "done": bool},
//    "indexed": {"topics": {topic: count}, "statistics": {topic: count}, "metadata": {...},
//                "chunks": n, "compressions": [..]}}
//
// Usage: node read_mcap.mjs FILE.mcap   (after `npm ci` in this directory)
// Exit 1 with the reader's error on stderr if either reader fails.
import { readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";

const path = process.argv[2];
if (!path) {
  console.error("usage: node read_mcap.mjs FILE.mcap");
  process.exit(2);
}
const bytes = new Uint8Array(await readFile(path));
const decoder = new TextDecoder();

function count(map, key) {
  map[key] = (map[key] ?? 0) + 1;
}

function streamed() {
  const reader = new McapStreamReader({ validateCrcs: true, includeChunks: true });
  reader.append(bytes);
  const channels = new Map();
  const out = { topics: {}, fields: {}, metadata: {}, compressions: [], done: false };
  for (let r; (r = reader.nextRecord()); ) {
    switch (r.type) {
      case "Channel":
        channels.set(r.id, r);
        break;
      case "Chunk":
        if (!out.compressions.includes(r.compression)) out.compressions.push(r.compression);
        break;
      case "Message": {
        const ch = channels.get(r.channelId);
        if (!ch) throw new Error(`message on unknown channel ${r.channelId}`);
        count(out.topics, ch.topic);
        if (ch.messageEncoding === "json") {
          const keys = new Set(out.fields[ch.topic] ?? []);
          for (const k of Object.keys(JSON.parse(decoder.decode(r.data)))) keys.add(k);
          out.fields[ch.topic] = [...keys].sort();
        }
        break;
      }
      case "Metadata":
        out.metadata[r.name] = Object.fromEntries(r.metadata);
        break;
    }
  }
  out.done = reader.done();
  if (!out.done) throw new Error(`stream ended early, ${reader.bytesRemaining()} bytes unparsed`);
  return out;
}

async function indexed() {
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable });
  const out = { topics: {}, statistics: {}, metadata: {}, chunks: reader.chunkIndexes.length };
  out.compressions = [...new Set(reader.chunkIndexes.map((c) => c.compression))];
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    count(out.topics, reader.channelsById.get(m.channelId).topic);
  }
  for (const [id, n] of reader.statistics?.channelMessageCounts ?? []) {
    out.statistics[reader.channelsById.get(id).topic] = Number(n);
  }
  for await (const m of reader.readMetadata()) {
    out.metadata[m.name] = Object.fromEntries(m.metadata);
  }
  return out;
}

try {
  const result = { stream: streamed(), indexed: await indexed() };
  console.log(JSON.stringify(result));
} catch (e) {
  console.error(`@mcap/core: ${path}: ${e?.stack ?? e}`);
  process.exit(1);
}
