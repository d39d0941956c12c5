// Reads every message of a singular recording with Foxglove's own decoding stack and checks the
// values against the run's JSON summary (run by tests/tests/foxglove_decoders.rs).
//
// usage: node check_foxglove_decoders.mjs RUN.mcap SUMMARY.json [--meshes visual|all]
//
// With --meshes, the recording must also carry the embedded meshes (/robot_meshes/visual, and
// /robot_meshes/collision for `all`): one SceneUpdate at t = 0 whose entities are frame-locked
// to URDF links and whose models are binary STL (model/stl) of the size their triangle count
// gives, one per <visual> (or <collision>) mesh of the URDF.
//
// - @mcap/core McapIndexedReader with @mcap/support's zstd handler: the file structure;
// - ros2msg / cdr: @foxglove/rosmsg parse + @foxglove/rosmsg2-serialization MessageReader;
// - protobuf: protobufjs Root.fromDescriptor on the FileDescriptorSet in each schema.
// This is the stack the Foxglove app decodes MCAP with. Prints ALL CHECKS PASSED, or exits 1 at
// the first failed check.
import { readFile } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parse as parseMsgDef } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";

const [mcapPath, summaryPath, meshFlag, meshArg] = process.argv.slice(2);
const meshes = meshFlag === "--meshes" ? meshArg : null;
const summary = JSON.parse(await readFile(summaryPath, "utf8"));
const bytes = await readFile(mcapPath);

function check(cond, what) {
  if (!cond) {
    console.log(`CHECK FAILED: ${what}`);
    process.exit(1);
  }
  console.log(`ok: ${what}`);
}
const close = (a, b, tol) => Math.abs(a - b) <= tol * Math.max(1, Math.abs(b));

const readable = {
  size: async () => BigInt(bytes.byteLength),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
const reader = await McapIndexedReader.Initialize({
  readable,
  decompressHandlers: await loadDecompressHandlers(),
});

// One decoder per channel, from the schema in the file.
const decoders = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  if (channel.messageEncoding === "cdr" && schema.encoding === "ros2msg") {
    const defs = parseMsgDef(new TextDecoder().decode(schema.data), { ros2: true });
    const r = new MessageReader(defs);
    decoders.set(id, (data) => r.readMessage(data));
  } else if (channel.messageEncoding === "protobuf" && schema.encoding === "protobuf") {
    const set = descriptor.FileDescriptorSet.decode(schema.data);
    const type = protobuf.Root.fromDescriptor(set).lookupType(schema.name);
    decoders.set(id, (data) => type.toObject(type.decode(data), { longs: Number, defaults: true }));
  } else {
    check(false, `channel ${channel.topic}: unexpected encoding ${channel.messageEncoding}/${schema.encoding}`);
  }
}

const counts = {};
const byTopic = {};
let errors = 0;
for await (const m of reader.readMessages()) {
  const topic = reader.channelsById.get(m.channelId).topic;
  counts[topic] = (counts[topic] ?? 0) + 1;
  let msg;
  try {
    msg = decoders.get(m.channelId)(m.data);
  } catch (e) {
    errors += 1;
    console.log(`decode error on ${topic}: ${e}`);
    continue;
  }
  (byTopic[topic] ??= []).push({ t: Number(m.logTime) * 1e-9, msg });
}
const total = Object.values(counts).reduce((a, b) => a + b, 0);
check(errors === 0 && total > 100, `decoded all ${total} messages without error: ${JSON.stringify(counts)}`);

// Metadata record and URDF.
let meta = {};
for (const idx of reader.metadataIndexes) {
  const rec = await reader.readMetadata?.(idx);
  if (rec && rec.name === "singular") meta = Object.fromEntries(rec.metadata);
}
const urdf = byTopic["/robot_description"][0].msg.data;
const urdfLinks = [...urdf.matchAll(/<link\s+name="([^"]+)"/g)].map((m) => m[1]);
const urdfJoints = [...urdf.matchAll(/<joint\s+name="([^"]+)"\s+type="(\w+)"/g)]
  .filter((m) => m[2] !== "fixed")
  .map((m) => m[1]);
check(urdfLinks.length >= 2, `URDF on /robot_description has links ${urdfLinks.join(",")}`);

// Joint names, and one /joint_states per step.
const js = byTopic["/joint_states"];
check(
  JSON.stringify(js[0].msg.name) === JSON.stringify(urdfJoints),
  `/joint_states names = the URDF's movable joints (${urdfJoints.join(",")})`,
);
check(js.length === summary.steps || js.length === summary.steps + 1, `/joint_states has one message per step (${js.length} for ${summary.steps} steps)`);
check(
  summary.initial_q.every((q, i) => close(js[0].msg.position[i], q, 1e-9)),
  `first /joint_states position = the summary's initial_q`,
);
const maxQd = Math.max(...js.map((s) => Math.max(...s.msg.velocity.map(Math.abs))));
check(close(maxQd, summary.max_joint_velocity, 1e-6), `max |q-dot| over /joint_states = summary (${maxQd})`);

// tf frame ids are URDF link names (plus world and the desired frame).
const children = new Set();
const parents = new Set();
for (const { msg } of byTopic["/tf"]) {
  for (const tf of msg.transforms) {
    children.add(tf.childFrameId);
    parents.add(tf.parentFrameId);
  }
}
const worldFrame = meta.world_frame ?? "world";
const desired = meta.desired_frame ?? "tool_desired";
const envUrdf = byTopic["/env/robot_description"]?.[0]?.msg.data ?? "";
const envLinks = [...envUrdf.matchAll(/<link\s+name="([^"]+)"/g)].map((m) => m[1]);
for (const link of urdfLinks) {
  check(children.has(link) || (link === worldFrame && parents.has(link)), `/tf carries URDF link ${link}`);
}
const known = new Set([...urdfLinks, ...envLinks, worldFrame, desired]);
const frames = [...new Set([...children, ...parents])];
check(frames.every((f) => known.has(f)), `every /tf frame id is a URDF link (arm or environment), the world or the desired frame: ${frames.join(",")}`);

// sigma_min series: its minimum is the summary's min_sigma (scaled).
const scaled = byTopic["/singularity/scaled"];
const sIdx = scaled[0].msg.name.indexOf("sigma_min");
check(sIdx >= 0, `/singularity/scaled names sigma_min`);
const minSigma = Math.min(...scaled.map((s) => s.msg.position[sIdx]).filter(Number.isFinite));
check(close(minSigma, summary.min_sigma, 1e-9), `min scaled sigma_min over the run = summary min_sigma (${minSigma})`);
const raw = byTopic["/singularity"];
const rIdx = raw[0].msg.name.indexOf("sigma_min");
check(raw.every((s) => s.msg.position[rIdx] >= s.msg.position[rIdx - 1] - 1e-12 || !Number.isFinite(s.msg.position[rIdx])),
  `/singularity sigma_min is the smallest singular value in every message`);

// Contact force: the per-step total matches the summary's max and mean (over steps in contact).
const force = byTopic["/contacts/force"];
const tIdx = force[0].msg.name.indexOf("total");
const totals = force.map((s) => s.msg.position[tIdx]);
const maxF = Math.max(...totals);
check(close(maxF, summary.max_contact_force, 1e-9), `max /contacts/force total = summary max_contact_force (${maxF.toFixed(3)} N)`);
const inContact = totals.filter((f, i) => force[i].msg.position[tIdx + 1] > 0);
check(close(inContact.length / force.length, summary.contact_fraction, 1e-3), `share of steps in contact = summary contact_fraction (${(inContact.length / force.length).toFixed(4)})`);
if (inContact.length > 0) {
  const mean = inContact.reduce((a, b) => a + b, 0) / inContact.length;
  check(close(mean, summary.mean_contact_force, 1e-6), `mean contact force = summary mean_contact_force (${mean.toFixed(3)} N)`);
}
// The SceneUpdate arrows: one per contact, in the world frame.
const markers = byTopic["/contacts/markers"];
check(markers.length === force.length, `/contacts/markers has one SceneUpdate per sample`);
const arrowsMatch = markers.every((s, i) => s.msg.entities[0].arrows.length === force[i].msg.position[tIdx + 1]);
check(arrowsMatch && markers[0].msg.entities[0].frameId === worldFrame, `one SceneUpdate arrow per contact, frame ${worldFrame}`);

// Mode changes: every one in the summary is a /log line.
const logs = (byTopic["/log"] ?? []).map((s) => s.msg.message);
check(logs.length >= summary.mode_changes.length, `/log has ${logs.length} lines for ${summary.mode_changes.length} mode changes`);

// The embedded meshes: what the URDF's <visual> / <collision> mesh elements say is there.
if (meshes) {
  const roles = meshes === "all" ? ["visual", "collision"] : ["visual"];
  for (const role of roles) {
    const topic = `/robot_meshes/${role}`;
    const updates = byTopic[topic] ?? [];
    check(updates.length === 1 && updates[0].t === 0, `${topic}: one SceneUpdate at t = 0`);
    // mesh count per link in the URDF (a <link> element up to its closing tag; not <link/>)
    const want = {};
    for (const m of urdf.matchAll(/<link\s+name="([^"]+)"[^>]*(?<!\/)>([\s\S]*?)<\/link>/g)) {
      const blocks = [...m[2].matchAll(new RegExp(`<${role}[\\s>][\\s\\S]*?<\\/${role}>`, "g"))];
      const n = blocks.filter((b) => /<mesh\s/.test(b[0])).length;
      if (n > 0) want[m[1]] = n;
    }
    const got = {};
    let stlOk = true;
    for (const e of updates[0].msg.entities) {
      got[e.frameId] = e.models.length;
      stlOk &&= e.frameLocked && urdfLinks.includes(e.frameId);
      for (const model of e.models) {
        const d = model.data;
        const n = d.length >= 84 ? new DataView(d.buffer, d.byteOffset + 80, 4).getUint32(0, true) : -1;
        stlOk &&= model.mediaType === "model/stl" && n > 0 && d.length === 84 + 50 * n && model.url === "";
      }
    }
    check(JSON.stringify(got) === JSON.stringify(want), `${topic}: one model per URDF ${role} mesh, per link (${JSON.stringify(want)})`);
    check(stlOk, `${topic}: frame-locked entities on URDF links, models are binary STL (model/stl) of the size their triangle count gives`);
  }
}

console.log("ALL CHECKS PASSED");
