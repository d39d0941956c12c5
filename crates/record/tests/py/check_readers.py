"""Third-party reader check for a `record` MCAP (run by tests/third_party_readers.rs).

usage: check_readers.py RUN.mcap KILLED.mcap.partial RERUN_BIN EXPECTED_COUNTS_JSON

1. Official Python readers: `mcap` (seeking reader, summary, metadata, attachments) with the
   `mcap_ros2` and `mcap_protobuf` decoders decode every message; counts and spot values match.
2. A killed run (truncated file, no summary) is read sequentially up to the damaged tail.
3. Rerun: `rerun mcap convert` + `rerun rrd print` show Transform3D, URDF geometry, named Scalars,
   Points3D and TextLog. Prints the entity -> components table it saw.

Exits non-zero on the first failed check; prints ALL CHECKS PASSED at the end.
"""

import collections
import json
import os
import re
import subprocess
import sys
import tempfile

from mcap.reader import NonSeekingReader, make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory
from mcap_ros2.decoder import DecoderFactory as Ros2DecoderFactory


def check(cond, what):
    if not cond:
        print(f"CHECK FAILED: {what}")
        sys.exit(1)
    print(f"ok: {what}")


def factories():
    return [Ros2DecoderFactory(), ProtobufDecoderFactory()]


def read_all(path, expected):
    counts = collections.Counter()
    first = {}
    last = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=factories())
        summary = reader.get_summary()
        check(summary is not None, "summary section present")
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            counts[channel.topic] += 1
            first.setdefault(channel.topic, (message, decoded))
            last[channel.topic] = (message, decoded)
            check_message(channel.topic, schema, message, decoded, quiet=True)
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        attachments = {a.name: a for a in reader.iter_attachments()}
    check(dict(counts) == expected, f"message counts per topic {dict(counts)}")
    stats = summary.statistics
    check(stats.message_count == sum(expected.values()), "statistics.message_count")

    js = first["/joint_states"][1]
    check(list(js.name) == ["j1", "j2"], "JointState names via mcap_ros2")
    check(len(js.position) == 2 and len(js.velocity) == 2 and len(js.effort) == 2, "JointState arrays")
    sg = first["/singularity"][1]
    check(
        list(sg.name)
        == ["sigma_1", "sigma_2", "sigma_min", "manipulability", "condition_number", "det_j", "region"],
        "singularity series names",
    )
    check(len(sg.position) == len(sg.name), "singularity values")
    te = first["/tracking_error"][1]
    check(list(te.name)[3] == "pos_norm" and len(te.position) == 8, "tracking error series")
    urdf = first["/robot_description"][1].data
    check(urdf.startswith("<?xml") and 'name="two_link"' in urdf, "robot_description URDF text")
    check('name="table"' in first["/env/robot_description"][1].data, "env robot_description")
    tf = first["/tf"][1]
    pairs = [(t.parent_frame_id, t.child_frame_id) for t in tf.transforms]
    check(("world", "base_link") in pairs and ("world", "tool_desired") in pairs, f"tf frames {pairs}")
    check(abs(tf.transforms[0].rotation.w - 1.0) < 1e-12, "tf identity quaternion")
    msg, pc = last["/contacts/points"]
    check(pc.point_stride == 40 and [f.name for f in pc.fields] == ["x", "y", "z", "force", "depth"],
          "PointCloud layout")
    su = first["/contacts/markers"][1]
    check(len(su.entities) == 1 and su.entities[0].id == "contacts", "SceneUpdate entity")
    logs = [m for m in [first["/log"], last["/log"]]]
    check(logs[0][1].message == "mode: tracking", "first Log line")
    check("singular" in metadata, "metadata record 'singular'")
    md = metadata["singular"]
    for key in ["schema_version", "scenario", "controller", "controller_params", "program_version"]:
        check(key in md, f"metadata key {key}")
    json.loads(md["controller_params"])
    check(set(attachments) == {"robot.urdf", "env.urdf"}, "attachments")
    check(attachments["robot.urdf"].create_time == 0 and attachments["robot.urdf"].log_time == 0,
          "attachment times are 0")
    return counts


def check_message(topic, schema, message, decoded, quiet):
    if message.log_time != message.publish_time:
        check(False, f"{topic}: log_time == publish_time")


def read_killed(path, full_counts):
    counts = collections.Counter()
    error = None
    with open(path, "rb") as f:
        reader = NonSeekingReader(f, validate_crcs=True, decoder_factories=factories())
        try:
            for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
                counts[channel.topic] += 1
        except Exception as e:  # the damaged tail
            error = repr(e)
    total = sum(counts.values())
    print(f"killed run: recovered {total} messages before the tail ({error})")
    check(counts["/joint_states"] > 0, "killed run: joint states recovered sequentially")
    check(total < sum(full_counts.values()), "killed run: fewer messages than the full run")


def parse_rrd_print(text):
    """entity -> {component -> rows}"""
    table = collections.defaultdict(lambda: collections.Counter())
    pat = re.compile(r"with (\d+) rows .* - (\S+) - data columns: \[(.*)\]")
    for line in text.splitlines():
        m = pat.search(line)
        if not m:
            continue
        rows, entity, cols = int(m.group(1)), m.group(2), m.group(3).split()
        for c in cols:
            table[entity][c] += rows
    return table


def rerun_recover(rerun, killed):
    """`rerun mcap convert --recover` rebuilds the summary of a killed run in memory."""
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "killed.mcap")  # rerun picks its importer by extension
        with open(killed, "rb") as f, open(src, "wb") as g:
            g.write(f.read())
        rrd = os.path.join(tmp, "killed.rrd")
        subprocess.run([rerun, "mcap", "convert", "--recover", "--timeline-type", "duration", src, "-o", rrd],
                       check=True, capture_output=True)
        out = subprocess.run([rerun, "rrd", "print", rrd], check=True, capture_output=True, text=True)
        table = parse_rrd_print(out.stdout)
    rows = table["/joint_states/position"]["Scalars:scalars"]
    print(f"killed run via rerun --recover: {rows} joint-state rows")
    check(rows > 0, "killed run: rerun mcap convert --recover reads it")


def rerun_checks(rerun, path, expected):
    with tempfile.TemporaryDirectory() as tmp:
        rrd = os.path.join(tmp, "run.rrd")
        subprocess.run([rerun, "mcap", "convert", "--timeline-type", "duration", path, "-o", rrd],
                       check=True, capture_output=True)
        out = subprocess.run([rerun, "rrd", "print", rrd], check=True, capture_output=True, text=True)
        table = parse_rrd_print(out.stdout)

        # Series names end up in SeriesLines:names: print one topic's table in full.
        small = os.path.join(tmp, "singularity.rrd")
        subprocess.run([rerun, "mcap", "convert", "--timeline-type", "duration", "-y", "^/singularity$",
                        path, "-o", small], check=True, capture_output=True)
        full = subprocess.run([rerun, "rrd", "print", "-vvv", small], check=True, capture_output=True,
                              text=True).stdout

    print("rerun entity -> components (rows):")
    for entity in sorted(table):
        if entity.startswith("/__"):
            continue
        comps = {c: n for c, n in table[entity].items() if not c.startswith("Mcap")}
        if comps:
            print(f"  {entity}: {comps}")

    n = expected["/joint_states"]
    tf_per_msg = 6
    check(table["/tf"]["Transform3D:child_frame"] == n * tf_per_msg, "rerun: /tf -> Transform3D per frame")
    check(table["/tf"]["Transform3D:quaternion"] == n * tf_per_msg, "rerun: Transform3D quaternion")
    check(table["/robot_description"]["TextDocument:text"] == 1, "rerun: robot_description TextDocument")
    geo = {e: c for e, c in table.items() if e.startswith("/two_link/visual_geometries/")}
    kinds = {k for c in geo.values() for k in c if k.split(":")[0] in ("Boxes3D", "Cylinders3D", "Ellipsoids3D")}
    check({"Boxes3D:half_sizes", "Cylinders3D:radii", "Ellipsoids3D:half_sizes"} <= kinds,
          f"rerun: URDF visual geometry {sorted(kinds)}")
    check(all("CoordinateFrame:frame" in c for c in geo.values()), "rerun: URDF geometry on link frames")
    check(table["/env/visual_geometries/table/visual_0"]["Boxes3D:half_sizes"] == 1, "rerun: env URDF geometry")
    for topic in ["/joint_states", "/singularity", "/singularity/scaled", "/tracking_error", "/contacts/force", "/health"]:
        check(table[f"{topic}/position"]["Scalars:scalars"] == n, f"rerun: {topic}/position -> Scalars")
        check(table[f"{topic}/position"]["SeriesLines:names"] == n, f"rerun: {topic}/position -> SeriesLines names")
    check(table["/log"]["TextLog:text"] == expected["/log"], "rerun: /log -> TextLog")
    check(table["/contacts/points"]["Points3D:positions"] == n, "rerun: /contacts/points -> Points3D")
    check("condition_number" in full and "sigma_min" in full, "rerun: singularity series names present")
    scene = table["/contacts/markers"]
    print(f"rerun: /contacts/markers (SceneUpdate) -> {dict(scene)} (not rendered by Rerun)")


def main():
    path, killed, rerun, expected_json = sys.argv[1:5]
    expected = json.loads(expected_json)
    counts = read_all(path, expected)
    read_killed(killed, counts)
    rerun_checks(rerun, path, expected)
    rerun_recover(rerun, killed)
    print("ALL CHECKS PASSED")


if __name__ == "__main__":
    main()
