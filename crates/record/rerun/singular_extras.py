"""Adds what Rerun's MCAP importer does not draw to a singular recording.

usage: singular_extras.py RUN.mcap OUT.rrd APPLICATION_ID RECORDING_ID

`rerun mcap convert` gives the arm (URDF geometry posed by /tf), the named series and the text
log. This script reads the same MCAP with the official `mcap` readers and writes a second .rrd,
with the same application and recording id, holding:

- /view/contacts: one Arrows3D per sample with contacts, along the contact normal, length ∝ force
  (the `foxglove.SceneUpdate` arrows of /contacts/markers, which Rerun does not render);
- /view/tool_desired: an axis triad in the desired tool frame;
- /view/paths/tip (magenta) and /view/paths/desired (green): the whole tip and desired-point
  paths (world frame);
- /view/sigma_min/{raw,scaled,singular_region}: σ_min, scaled σ_min, and the scaled σ_min again
  only where the controller's status (the `region` series) is a singularity-handling one, i.e.
  not tracking or saturated (a thick red overlay: the singular region);
- /view/tracking/{position_mm,orientation_deg}: the tracking-error norms;
- /view/joints/{position,velocity,effort}/<joint>: q, q̇ and τ as fractions of their URDF
  limits (±1 = at the limit), with the ±1 limit lines;
- /view/contact_force/total: the summed normal force (N);
- /view/meshes/{visual,collision}/<link>/<k>: the meshes embedded on /robot_meshes/visual and
  /robot_meshes/collision (`foxglove.SceneUpdate` models with STL data, which Rerun's importer
  does not render) as Asset3D in the link's tf frame, so the arm is drawn without its package
  path.

Every series is logged on `message_log_time` as a duration (simulation time), the timeline that
`rerun mcap convert --timeline-type duration` gives the rest of the file.
"""
import json
import math
import sys
import xml.etree.ElementTree as ET

import numpy as np
import rerun as rr
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory
from mcap_ros2.decoder import DecoderFactory as Ros2DecoderFactory

TIMELINE = "message_log_time"
MAX_PATH_POINTS = 4000
# `region` on /singularity is the controller status code; 0 tracking and 2 saturated are the
# statuses outside any singularity handling.
TRACKING_CODES = (0.0, 2.0)
MESH_TOPICS = {"/robot_meshes/visual": "visual", "/robot_meshes/collision": "collision"}


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_rotate(q, v):
    x, y, z, w = q
    u = np.array([x, y, z])
    v = np.asarray(v, dtype=float)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def compose(parent_from_mid, mid_from_child):
    (t1, q1), (t2, q2) = parent_from_mid, mid_from_child
    return (t1 + quat_rotate(q1, t2), quat_mul(q1, q2))


def log_meshes(role, msg):
    """The SceneUpdate's embedded models as static Asset3D, each in its entity's tf frame."""
    for e in msg.entities:
        link = rr.escape_entity_path_part(e.frame_id)
        for k, m in enumerate(e.models):
            if not m.data:
                continue
            c = m.color
            entity = f"/view/meshes/{role}/{link}/{k}"
            rr.log(entity, rr.CoordinateFrame(e.frame_id), static=True)
            rr.log(entity, rr.Asset3D(contents=bytes(m.data), media_type=m.media_type, albedo_factor=[c.r, c.g, c.b, c.a]), static=True)


def urdf_limits(urdf_text, joint_names):
    """(lower, upper, velocity, effort) per joint from the URDF; None where absent."""
    root = ET.fromstring(urdf_text)
    # the robot's own <joint> elements only: a <transmission> names its joints too, without limits
    by_name = {j.get("name"): j for j in root.findall("joint")}
    out = []
    for name in joint_names:
        lim = by_name.get(name)
        lim = lim.find("limit") if lim is not None else None
        get = lambda k: float(lim.get(k)) if lim is not None and lim.get(k) is not None else None
        out.append((get("lower"), get("upper"), get("velocity"), get("effort")))
    return out


def fraction(v, lo, hi):
    """v mapped so that lo -> -1 and hi -> +1 (NaN without a usable range)."""
    if lo is None or hi is None or not hi > lo:
        return float("nan")
    return (2.0 * v - (lo + hi)) / (hi - lo)


def tip_chain(frames, link_names, world):
    """The edges from `world` to the deepest link of `link_names` (the tool), in order."""
    parent_of = {c: p for p, c in frames}
    def chain(link):
        out = []
        while link in parent_of:
            out.append((parent_of[link], link))
            link = parent_of[link]
        return out[::-1] if link == world else None
    best = []
    for link in link_names:
        c = chain(link)
        if c is not None and len(c) > len(best):
            best = c
    return best


def main():
    path, out, app_id, rec_id = sys.argv[1:5]
    meta, urdf = {}, None
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[Ros2DecoderFactory(), ProtobufDecoderFactory()])
        for rec in reader.iter_metadata():
            if rec.name == "singular":
                meta = dict(rec.metadata)
    joint_names = json.loads(meta.get("joint_names", "[]"))
    link_names = json.loads(meta.get("link_names", "[]"))
    frames = [tuple(e) for e in json.loads(meta.get("frames", "[]"))]
    world = meta.get("world_frame", "world") or "world"
    desired = meta.get("desired_frame", "")
    chain = tip_chain(frames, link_names, world)

    rr.init(app_id, recording_id=rec_id, spawn=False)
    rr.save(out)
    # A coordinate frame is not inherited by child entities: name it on each 3D entity.
    for entity in ["/view/contacts", "/view/paths/tip", "/view/paths/desired"]:
        rr.log(entity, rr.CoordinateFrame(world), static=True)
    if desired:
        rr.log("/view/tool_desired", rr.CoordinateFrame(desired), rr.TransformAxes3D(0.15, show_frame=True), static=True)
    for name, color in [("raw", [30, 120, 220]), ("scaled", [120, 60, 180])]:
        rr.log(f"/view/sigma_min/{name}", rr.SeriesLines(names=f"sigma_min {name}", colors=color, widths=1.5), static=True)
    rr.log("/view/sigma_min/singular_region", rr.SeriesLines(names="singular region (controller handling it)", colors=[230, 40, 40], widths=6.0), static=True)
    rr.log("/view/tracking/position_mm", rr.SeriesLines(names="position error [mm]"), static=True)
    rr.log("/view/tracking/orientation_deg", rr.SeriesLines(names="orientation error [deg]"), static=True)
    rr.log("/view/contact_force/total", rr.SeriesLines(names="total normal force [N]"), static=True)
    for kind in ["position", "velocity", "effort"]:
        for j in joint_names:
            rr.log(f"/view/joints/{kind}/{j}", rr.SeriesLines(names=j), static=True)
        for side in ["lower", "upper"]:
            rr.log(f"/view/joints/{kind}/limit_{side}", rr.SeriesLines(names=f"limit ({side})", colors=[120, 120, 120], widths=1.0), static=True)

    limits = None
    last_region = 0.0
    tip_path, desired_path = [], []
    t_first = t_last = None
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[Ros2DecoderFactory(), ProtobufDecoderFactory()])
        for schema, channel, message, msg in reader.iter_decoded_messages():
            topic, t_ns = channel.topic, message.log_time
            if topic == "/robot_description":
                urdf = msg.data
                limits = urdf_limits(urdf, joint_names)
                continue
            rr.set_time(TIMELINE, duration=np.timedelta64(t_ns, "ns"))
            t_first = t_ns if t_first is None else t_first
            t_last = t_ns
            if topic == "/tf":
                poses = {}
                for tf in msg.transforms:
                    tr, q = tf.translation, tf.rotation
                    poses[(tf.parent_frame_id, tf.child_frame_id)] = (np.array([tr.x, tr.y, tr.z]), (q.x, q.y, q.z, q.w))
                    if tf.child_frame_id == desired:
                        desired_path.append([tr.x, tr.y, tr.z])
                if chain and all(e in poses for e in chain):
                    pose = (np.zeros(3), (0.0, 0.0, 0.0, 1.0))
                    for e in chain:
                        pose = compose(pose, poses[e])
                    tip_path.append(pose[0].tolist())
            elif topic == "/joint_states" and limits:
                for kind, values in [("position", msg.position), ("velocity", msg.velocity), ("effort", msg.effort)]:
                    for j, v, (lo, hi, vmax, emax) in zip(joint_names, values, limits):
                        if kind == "position":
                            frac = fraction(v, lo, hi)
                        else:
                            m = vmax if kind == "velocity" else emax
                            frac = v / m if m else float("nan")
                        rr.log(f"/view/joints/{kind}/{j}", rr.Scalars(frac))
            elif topic in ("/singularity", "/singularity/scaled"):
                values = dict(zip(msg.name, msg.position))
                if topic == "/singularity":
                    rr.log("/view/sigma_min/raw", rr.Scalars(values["sigma_min"]))
                    region = values.get("region", 0.0)
                    last_region = region
                else:
                    rr.log("/view/sigma_min/scaled", rr.Scalars(values["sigma_min"]))
                    marked = values["sigma_min"] if last_region not in TRACKING_CODES else float("nan")
                    rr.log("/view/sigma_min/singular_region", rr.Scalars(marked))
            elif topic == "/tracking_error":
                values = dict(zip(msg.name, msg.position))
                rr.log("/view/tracking/position_mm", rr.Scalars(1e3 * values["pos_norm"]))
                rr.log("/view/tracking/orientation_deg", rr.Scalars(math.degrees(values["rot_norm"])))
            elif topic == "/contacts/force":
                values = dict(zip(msg.name, msg.position))
                rr.log("/view/contact_force/total", rr.Scalars(values["total"]))
            elif topic in MESH_TOPICS:
                log_meshes(MESH_TOPICS[topic], msg)
            elif topic == "/contacts/markers":
                arrows = [a for e in msg.entities for a in e.arrows]
                origins, vectors = [], []
                for a in arrows:
                    p, q = a.pose.position, a.pose.orientation
                    length = a.shaft_length + a.head_length
                    origins.append([p.x, p.y, p.z])
                    vectors.append(quat_rotate((q.x, q.y, q.z, q.w), [length, 0.0, 0.0]).tolist())
                # An empty batch clears the arrows of the previous sample.
                rr.log("/view/contacts", rr.Arrows3D(origins=origins, vectors=vectors, colors=[255, 90, 25], radii=0.006))

    # The limit lines, across the whole run.
    if t_first is not None:
        for t_ns in (t_first, t_last):
            rr.set_time(TIMELINE, duration=np.timedelta64(t_ns, "ns"))
            for kind in ["position", "velocity", "effort"]:
                rr.log(f"/view/joints/{kind}/limit_lower", rr.Scalars(-1.0))
                rr.log(f"/view/joints/{kind}/limit_upper", rr.Scalars(1.0))
    for name, pts, color in [("tip", tip_path, [200, 40, 200]), ("desired", desired_path, [40, 170, 40])]:
        if pts:
            step = max(1, len(pts) // MAX_PATH_POINTS)
            rr.log(f"/view/paths/{name}", rr.LineStrips3D([pts[::step] + [pts[-1]]], colors=color, radii=0.003), static=True)
    rr.disconnect()
    print(f"extras: {len(tip_path)} tip poses, {len(desired_path)} desired poses -> {out}")


if __name__ == "__main__":
    main()
