#!/usr/bin/env node
// Reads what `skytopia export` writes with @mcap/core, the MCAP library of Foxglove's own tools:
// an episode and a comparison of the sample database (tests/server/mcap/make_sample_db.cpp), each
// opened with the indexed reader (footer, summary, chunk indexes, message indexes, CRCs) and read
// again front to back with the stream reader. Every channel's message count and first and last log
// times must be what the export's --json summary says, every message JSON, and neither reader may
// throw or print a warning.
//
//   node e2e/mcap_read.mjs --bin ../build/dev/bin/skytopia --make-db ../build/dev/bin/make_sample_db
//
// Prints one line per file; exits 0 on success, 1 with the first failure.
import { McapIndexedReader, McapStreamReader } from '@mcap/core';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { open } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';

function parseArgs(argv) {
  const args = {};
  for (let k = 0; k < argv.length; k += 2) {
    if (!['--bin', '--make-db'].includes(argv[k]) || argv[k + 1] === undefined)
      throw new Error(`usage: mcap_read.mjs --bin SKYTOPIA --make-db MAKE_SAMPLE_DB (bad '${argv[k]}')`);
    args[argv[k].slice(2).replace('-', '_')] = argv[k + 1];
  }
  if (!args.bin || !args.make_db) throw new Error('usage: mcap_read.mjs --bin SKYTOPIA --make-db MAKE_SAMPLE_DB');
  return args;
}

function check(condition, message) {
  if (!condition) throw new Error(message);
}

function run(cmd, args) {
  const r = spawnSync(cmd, args, { encoding: 'utf8' });
  check(r.status === 0, `${path.basename(cmd)} ${args.join(' ')} exited ${r.status}: ${r.stderr}`);
  return r.stdout;
}

/** A readable over a file, as McapIndexedReader wants it. */
async function fileReadable(file) {
  const handle = await open(file, 'r');
  const { size } = await handle.stat();
  return {
    handle,
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      const { bytesRead } = await handle.read(buffer, 0, buffer.length, Number(offset));
      check(bytesRead === buffer.length, `short read at ${offset}`);
      return buffer;
    },
  };
}

/** Per topic: count, first and last log time (ns, as BigInt), from a stream of messages. */
function tally(channelsById, messages) {
  const seen = new Map();
  for (const m of messages) {
    const channel = channelsById.get(m.channelId);
    check(channel, `a message on unknown channel ${m.channelId}`);
    const t = seen.get(channel.topic) ?? { count: 0, first: undefined, last: undefined };
    t.count += 1;
    if (t.first === undefined || m.logTime < t.first) t.first = m.logTime;
    if (t.last === undefined || m.logTime > t.last) t.last = m.logTime;
    seen.set(channel.topic, t);
    JSON.parse(new TextDecoder().decode(m.data));  // throws on a message that is not JSON
  }
  return seen;
}

function compare(where, summary, seen) {
  for (const c of summary.channels) {
    const t = seen.get(c.topic) ?? { count: 0 };
    check(t.count === c.messages, `${where}: ${c.topic} has ${t.count} messages, the export says ${c.messages}`);
    if (c.messages === 0) continue;
    check(t.first === BigInt(c.first_log_time), `${where}: ${c.topic} starts at ${t.first}, not ${c.first_log_time}`);
    check(t.last === BigInt(c.last_log_time), `${where}: ${c.topic} ends at ${t.last}, not ${c.last_log_time}`);
  }
  check(seen.size === summary.channels.filter((c) => c.messages > 0).length, `${where}: topics the export did not list`);
}

async function readIndexed(file, summary) {
  const readable = await fileReadable(file);
  try {
    const reader = await McapIndexedReader.Initialize({ readable });
    check(reader.channelsById.size === summary.channels.length, `indexed: ${reader.channelsById.size} channels`);
    for (const channel of reader.channelsById.values()) {
      const schema = reader.schemasById.get(channel.schemaId);
      check(schema && schema.encoding === 'jsonschema', `indexed: ${channel.topic} has no jsonschema schema`);
      check(channel.messageEncoding === 'json', `indexed: ${channel.topic} is not json`);
      JSON.parse(new TextDecoder().decode(schema.data));
    }
    check(reader.chunkIndexes.length === summary.chunks, `indexed: ${reader.chunkIndexes.length} chunk indexes`);
    const stats = reader.statistics;
    check(stats && stats.messageCount === BigInt(summary.messages), 'indexed: statistics message count');
    for (const [id, n] of stats.channelMessageCounts) {
      const c = summary.channels.find((s) => s.topic === reader.channelsById.get(id).topic);
      check(c && BigInt(c.messages) === n, `indexed: statistics count of channel ${id}`);
    }
    const messages = [];
    for await (const m of reader.readMessages()) messages.push(m);
    for (let i = 1; i < messages.length; ++i)
      check(messages[i - 1].logTime <= messages[i].logTime, 'indexed: messages out of log-time order');
    compare('indexed', summary, tally(reader.channelsById, messages));
    const camera = messages.find((m) => reader.channelsById.get(m.channelId).topic.endsWith('/camera'));
    if (camera) {
      const image = JSON.parse(new TextDecoder().decode(camera.data));
      const jpeg = Buffer.from(image.data, 'base64');
      check(image.format === 'jpeg' && jpeg[0] === 0xff && jpeg[1] === 0xd8, 'indexed: the camera frame is not a JPEG');
    }
  } finally {
    await readable.handle.close();
  }
}

function readStream(file, summary) {
  const reader = new McapStreamReader();
  reader.append(new Uint8Array(readFileSync(file)));
  const channelsById = new Map();
  const messages = [];
  let footer = false;
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type === 'Channel') channelsById.set(record.id, record);
    if (record.type === 'Message') messages.push(record);
    if (record.type === 'Footer') footer = true;
  }
  check(footer && reader.done(), 'stream: the file did not end with a footer');
  compare('stream', summary, tally(channelsById, messages));
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const warnings = [];
  for (const level of ['warn', 'error']) {
    const original = console[level];
    console[level] = (...parts) => {
      warnings.push(parts.join(' '));
      original(...parts);
    };
  }
  const dir = mkdtempSync(path.join(tmpdir(), 'mcap_read_'));
  try {
    const db = path.join(dir, 'episodes.db');
    run(args.make_db, [db]);
    for (const [name, what] of [['episode', ['1']], ['comparison', ['--comparison', 'c1']]]) {
      const file = path.join(dir, `${name}.mcap`);
      const summary = JSON.parse(run(args.bin, ['export', ...what, '--db', db, '--out', file, '--json']));
      await readIndexed(file, summary);
      readStream(file, summary);
      check(warnings.length === 0, `warnings: ${warnings.join('; ')}`);
      console.log(`ok   ${name}: ${summary.channels.length} channels, ${summary.messages} messages, ${summary.chunks} chunks`);
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

main().catch((e) => {
  console.log(`FAIL ${e.message}`);
  process.exit(1);
});
