"""Third-party check of a recorded scenario (run by tests/tests/recording_viewers.rs).

usage: check_scenario_recording.py RUN.mcap RERUN_BIN ROBOT_NAME LINK1,LINK2,...

1. The official Python `mcap` reader with the `mcap_ros2` and `mcap_protobuf` decoders decodes
   every message of the file.
2. `rerun mcap convert` + `rerun rrd print`: a Transform3D for every URDF link (as a child frame
   in /tf), the URDF geometry on the link frames, Scalars for /singularity (σ_min) and
   /tracking_error, and TextLog entries on /log for the mode changes.
Prints ALL CHECKS PASSED at the end; exits non-zero on the first failed check.
"""
import collections
import os
import re
import subprocess
import sys
import tempfile

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory
from mcap_ros2.decoder import DecoderFactory as Ros2DecoderFactory


def check(cond, what):
    if not cond:
        print(f"CHECK FAILED: {what}")
        sys.exit(1)
    print(f"ok: {what}")


path, rerun, robot, links = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split(",")
counts = collections.Counter()
children = set()
sing_names = None
logs = []
with open(path, "rb") as f:
    reader = make_reader(f, decoder_factories=[Ros2DecoderFactory(), ProtobufDecoderFactory()])
    for schema, channel, message, decoded in reader.iter_decoded_messages():
        counts[channel.topic] += 1
        if channel.topic == "/tf":
            children.update(t.child_frame_id for t in decoded.transforms)
        elif channel.topic == "/singularity" and sing_names is None:
            sing_names = list(decoded.name)
        elif channel.topic == "/log":
            logs.append(decoded.message)
check(sum(counts.values()) > 100, f"decoded every message: {dict(counts)}")
for link in links[1:]:
    check(link in children, f"/tf carries link {link}")
check(sing_names is not None and "sigma_min" in sing_names, f"/singularity names {sing_names}")
check(len(logs) >= 2, f"mode-change logs: {logs}")

with tempfile.TemporaryDirectory() as tmp:
    rrd = os.path.join(tmp, "run.rrd")
    subprocess.run([rerun, "mcap", "convert", "--timeline-type", "duration", path, "-o", rrd], check=True, capture_output=True)
    out = subprocess.run([rerun, "rrd", "print", rrd], check=True, capture_output=True, text=True).stdout
table = collections.defaultdict(collections.Counter)
pat = re.compile(r"with (\d+) rows .* - (\S+) - data columns: \[(.*)\]")
for line in out.splitlines():
    m = pat.search(line)
    if m:
        for c in m.group(3).split():
            table[m.group(2)][c] += int(m.group(1))
check(table["/tf"]["Transform3D:child_frame"] >= counts["/tf"] * (len(links) - 1), "rerun: a Transform3D per link per /tf message")
geo = [e for e in table if e.startswith(f"/{robot}/visual_geometries/")]
check(len(geo) >= 3, f"rerun: URDF geometry entities {geo[:4]}...")
for topic in ["/singularity", "/tracking_error"]:
    check(table[f"{topic}/position"]["Scalars:scalars"] == counts[topic], f"rerun: {topic} -> Scalars")
check(table["/log"]["TextLog:text"] == counts["/log"], "rerun: /log -> TextLog")
print("ALL CHECKS PASSED")
