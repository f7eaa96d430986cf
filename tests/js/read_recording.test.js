// Independent reader test: opens a fluidcast recording with @mcap/core (the MCAP reference
// reader from npm, with its zstd/lz4 helpers) and checks what fluidcast-test-recorder says it
// wrote: message count, log/publish times, the schema, and the first frame's bytes.
// Usage: node read_recording.test.js FILE.mcap FILE.mcap.json
"use strict";
const fs = require("node:fs/promises");
const assert = require("node:assert/strict");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");

async function main() {
  const [file, expectedFile] = process.argv.slice(2);
  if (!file || !expectedFile) throw new Error("usage: node read_recording.test.js FILE.mcap FILE.mcap.json");
  const expected = JSON.parse(await fs.readFile(expectedFile, "utf8"));
  await zstd.isLoaded;
  await lz4.isLoaded;
  const decompressHandlers = {
    zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
    lz4: (buffer, size) => lz4(buffer, Number(size)),
  };
  const handle = await fs.open(file, "r");
  const readable = {
    size: async () => BigInt((await handle.stat()).size),
    read: async (offset, size) => {
      const out = new Uint8Array(Number(size));
      await handle.read(out, 0, Number(size), Number(offset));
      return out;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });

  assert.equal(reader.header.profile, "fluidcast");
  const schemas = [...reader.schemasById.values()];
  assert.equal(schemas.length, 1);
  assert.equal(schemas[0].name, "fluidcast.wire.Message");
  assert.equal(schemas[0].encoding, "flatbuffer");
  assert.equal(Buffer.from(schemas[0].data.subarray(4, 8)).toString(), "BFBS");
  const topics = [...reader.channelsById.values()].map((c) => c.topic).sort();
  assert.deepEqual(topics, ["/frames", "/scene"]);
  assert.equal(reader.statistics.messageCount, BigInt(expected.frames + 1));

  const frames = [];
  for await (const m of reader.readMessages({ topics: ["/frames"], validateCrcs: true })) frames.push(m);
  assert.equal(frames.length, expected.frames, "frame count");
  frames.forEach((m, i) => {
    assert.equal(m.logTime, BigInt(expected.log_times[i]), `log time of frame ${i}`);
    assert.equal(m.publishTime, BigInt(expected.publish_times[i]), `publish time of frame ${i}`);
    assert.equal(m.sequence, i, `sequence of frame ${i}`);
  });
  assert.equal(Buffer.from(frames[0].data).toString("hex"), expected.first_frame_hex, "first frame bytes");
  // FlatBuffers file identifier at bytes 4..8 of the plain (unprefixed) buffer.
  assert.equal(Buffer.from(frames[0].data.subarray(4, 8)).toString(), "FLC1");

  let scenes = 0;
  for await (const m of reader.readMessages({ topics: ["/scene"] })) scenes += m.data.length > 0 ? 1 : 0;
  assert.equal(scenes, 1);
  const metadata = [];
  for await (const m of reader.readMetadata({ name: "scene" })) metadata.push(m);
  assert.equal(metadata.length, 1);
  assert.equal(metadata[0].metadata.get("scene_name"), "test_recorder");

  // The streaming reader checks every record linearly, CRCs included.
  const streamer = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  streamer.append(await fs.readFile(file));
  let streamed = 0, footer = false;
  for (let r; (r = streamer.nextRecord()); ) {
    if (r.type === "Message") streamed++;
    if (r.type === "Footer") footer = true;
  }
  assert.ok(streamer.done(), "stream reader reached the end");
  assert.ok(footer);
  assert.equal(streamed, expected.frames + 1);
  await handle.close();
  console.log(`${file}: ${frames.length} frames read by @mcap/core, times and first frame match`);
}

main().catch((err) => {
  console.error(err);
  process.exit(1);
});
