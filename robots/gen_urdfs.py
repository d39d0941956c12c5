#!/usr/bin/env python3
"""Generate the URDF files under robots/ from their D-H tables.

The URDFs are checked in; this script is what wrote them. Edit the tables here and re-run
(`python3 robots/gen_urdfs.py`), then run `python3 robots/check_dh.py`, which re-derives
everything from the URDF text alone and compares it with independent D-H tables.

Needs only the Python standard library.

Construction (standard D-H, A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), theta_i = q_i + offset_i):
  * URDF link `link<i>` frame = D-H frame (i-1) * Rz(theta_i)   ("mid-frame").
  * joint<i>: parent link<i-1> (link0 = `base`), axis 0 0 1,
    origin = Tz(d_{i-1}) Tx(a_{i-1}) Rx(alpha_{i-1}) * Rz(offset_i)   (i = 1: Rz(offset_1)).
  * tool_joint (fixed): link<n> -> `tool`, origin Tz(d_n) Tx(a_n) Rx(alpha_n), so `tool` = D-H frame n.
  * Inertial of link<i>: CoM c_i and inertia I_i are given in D-H frame i. Frame i = link<i> *
    Tz(d_i) Tx(a_i) Rx(alpha_i), so the inertial origin is xyz = (a_i, 0, d_i) + Rx(alpha_i) c_i,
    rpy = (alpha_i, 0, 0), and the tensor is written unchanged (D-H frame-i axes).
"""

import math
import os

PI = math.pi
HERE = os.path.dirname(os.path.abspath(__file__))


# ----------------------------------------------------------------------------- small math
def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rx(t):
    c, s = math.cos(t), math.sin(t)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def rz(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def ry(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def rpy_to_matrix(r, p, y):
    # URDF: R = Rz(yaw) Ry(pitch) Rx(roll)
    return matmul(rz(y), matmul(ry(p), rx(r)))


def matrix_to_rpy(m):
    """Inverse of rpy_to_matrix (handles the pitch = +-pi/2 gimbal lock)."""
    sp = -m[2][0]
    if abs(abs(sp) - 1.0) < 1e-12:
        p = math.copysign(PI / 2, sp)
        y = 0.0
        # R = Ry(p) Rx(r): m[0][1] = sin(p) sin(r), m[1][1] = cos(r)
        r = math.atan2(m[0][1] * math.copysign(1.0, sp), m[1][1])
    else:
        p = math.asin(max(-1.0, min(1.0, sp)))
        r = math.atan2(m[2][1], m[2][2])
        y = math.atan2(m[1][0], m[0][0])
    back = rpy_to_matrix(r, p, y)
    err = max(abs(back[i][j] - m[i][j]) for i in range(3) for j in range(3))
    assert err < 1e-14, (m, (r, p, y), err)
    return (r, p, y)


def clean(v):
    """Snap float noise to exact 0 and to +-pi/2, +-pi so the text stays readable."""
    for exact in (0.0, PI / 2, -PI / 2, PI, -PI):
        if abs(v - exact) < 1e-14:
            return exact
    return v


def fmt(v):
    v = clean(v)
    if v == 0.0:
        return "0"
    return repr(float(v))


def vec(vs):
    return " ".join(fmt(v) for v in vs)


# ----------------------------------------------------------------------------- XML pieces
def geom_xml(g):
    kind = g["kind"]
    if kind == "cylinder":
        return f'<cylinder radius="{fmt(g["radius"])}" length="{fmt(g["length"])}"/>'
    if kind == "sphere":
        return f'<sphere radius="{fmt(g["radius"])}"/>'
    if kind == "box":
        return f'<box size="{vec(g["size"])}"/>'
    raise ValueError(kind)


# Cylinder along a given local axis: URDF cylinders run along their own z.
AXIS_RPY = {"x": (0.0, PI / 2, 0.0), "y": (PI / 2, 0.0, 0.0), "z": (0.0, 0.0, 0.0)}

COLORS = {
    "dark_grey": (0.25, 0.25, 0.27, 1.0),
    "grey": (0.6, 0.6, 0.62, 1.0),
    "blue": (0.15, 0.35, 0.75, 1.0),
    "orange": (0.95, 0.55, 0.15, 1.0),
    "light": (0.9, 0.85, 0.75, 1.0),
    "red": (0.85, 0.1, 0.1, 1.0),
    "green": (0.2, 0.65, 0.3, 1.0),
}


def shapes_xml(shapes, ind, with_collision=True):
    out = []
    for s in shapes:
        rpy = s.get("rpy", AXIS_RPY[s.get("axis", "z")])
        origin = f'<origin xyz="{vec(s["xyz"])}" rpy="{vec(rpy)}"/>'
        col = s["color"]
        rgba = " ".join(repr(c) for c in COLORS[col])
        g = geom_xml(s)
        out.append(f"{ind}<visual>")
        out.append(f"{ind}  {origin}")
        out.append(f"{ind}  <geometry>{g}</geometry>")
        out.append(f'{ind}  <material name="{col}"><color rgba="{rgba}"/></material>')
        out.append(f"{ind}</visual>")
        if with_collision and not s.get("visual_only", False):
            out.append(f"{ind}<collision>")
            out.append(f"{ind}  {origin}")
            out.append(f"{ind}  <geometry>{g}</geometry>")
            out.append(f"{ind}</collision>")
    return out


def inertial_xml(dh_row, dyn, ind, comment=None):
    d, a, alpha = dh_row["d"], dh_row["a"], dh_row["alpha"]
    m, c, inertia = dyn["m"], dyn["c"], dyn["I"]
    rc = [sum(rx(alpha)[i][k] * c[k] for k in range(3)) for i in range(3)]
    xyz = (a + rc[0], rc[1], d + rc[2])
    ixx, iyy, izz = inertia[:3]
    ixy, iyz, ixz = inertia[3:] if len(inertia) > 3 else (0.0, 0.0, 0.0)
    out = [f"{ind}<inertial>"]
    if comment:
        out.append(f"{ind}  <!-- {comment} -->")
    out += [
        f'{ind}  <origin xyz="{vec(xyz)}" rpy="{vec((alpha, 0.0, 0.0))}"/>',
        f'{ind}  <mass value="{fmt(m)}"/>',
        f'{ind}  <inertia ixx="{fmt(ixx)}" ixy="{fmt(ixy)}" ixz="{fmt(ixz)}" '
        f'iyy="{fmt(iyy)}" iyz="{fmt(iyz)}" izz="{fmt(izz)}"/>',
        f"{ind}</inertial>",
    ]
    return out


def dh_origin(prev, offset):
    """Tz(d) Tx(a) Rx(alpha) * Rz(offset) -> (xyz, rpy)."""
    if prev is None:
        d = a = alpha = 0.0
    else:
        d, a, alpha = prev["d"], prev["a"], prev["alpha"]
    r = matmul(rx(alpha), rz(offset))
    return (a, 0.0, d), matrix_to_rpy(r)


def build_dh_robot(spec):
    n = len(spec["dh"])
    L = []
    L.append('<?xml version="1.0"?>')
    L.append(f'<robot name="{spec["name"]}">')
    for line in spec["header"].strip("\n").split("\n"):
        L.append(f"  <!-- {line} -->" if line.strip() else "")
    L.append("")
    # world and base
    L.append('  <link name="world"/>')
    L.append("")
    L.append('  <joint name="world_to_base" type="fixed">')
    L.append("    <parent link=\"world\"/>")
    L.append("    <child link=\"base\"/>")
    L.append(f'    <origin xyz="0 0 0" rpy="{vec(spec["world_to_base_rpy"])}"/>')
    L.append("  </joint>")
    L.append("")
    L.append('  <!-- base = D-H frame 0 -->')
    L.append('  <link name="base">')
    L += shapes_xml(spec["base_shapes"], "    ")
    L.append("  </link>")
    for i in range(1, n + 1):
        row = spec["dh"][i - 1]
        prev = spec["dh"][i - 2] if i > 1 else None
        xyz, rpy = dh_origin(prev, row["offset"])
        lo, hi, vel, eff = spec["limits"][i - 1]
        parent = "base" if i == 1 else f"link{i - 1}"
        L.append("")
        desc = f"joint{i}: origin = " + (
            f"Tz(d{i-1}) Tx(a{i-1}) Rx(alpha{i-1})" if i > 1 else "identity")
        if row["offset"] != 0.0:
            desc += f" * Rz(offset{i} = {row['offset_text']})"
        L.append(f"  <!-- {desc} -->")
        L.append(f'  <joint name="joint{i}" type="revolute">')
        L.append(f'    <parent link="{parent}"/>')
        L.append(f'    <child link="link{i}"/>')
        L.append(f'    <origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>')
        L.append('    <axis xyz="0 0 1"/>')
        L.append(f'    <limit lower="{fmt(lo)}" upper="{fmt(hi)}" velocity="{fmt(vel)}" effort="{fmt(eff)}"/>')
        L.append("  </joint>")
        L.append("")
        L.append(f"  <!-- link{i} frame = D-H frame {i-1} * Rz(theta{i}); "
                 f"D-H frame {i} = link{i} * Tz(d{i}) Tx(a{i}) Rx(alpha{i}) -->")
        L.append(f'  <link name="link{i}">')
        L += inertial_xml(row, spec["dyn"][i - 1], "    ", spec["dyn"][i - 1].get("comment"))
        L += shapes_xml(spec["link_shapes"][i - 1], "    ")
        L.append("  </link>")
    last = spec["dh"][-1]
    L.append("")
    L.append(f"  <!-- tool = D-H frame {n}: Tz(d{n}) Tx(a{n}) Rx(alpha{n}) -->")
    L.append('  <joint name="tool_joint" type="fixed">')
    L.append(f'    <parent link="link{n}"/>')
    L.append('    <child link="tool"/>')
    L.append(f'    <origin xyz="{vec((last["a"], 0.0, last["d"]))}" rpy="{vec((last["alpha"], 0.0, 0.0))}"/>')
    L.append("  </joint>")
    L.append("")
    L.append('  <link name="tool">')
    L += shapes_xml(spec["tool_shapes"], "    ", with_collision=False)
    L.append("  </link>")
    L.append("</robot>")
    return "\n".join(L) + "\n"


def dh(d, a, alpha, offset=0.0, offset_text=""):
    return {"d": d, "a": a, "alpha": alpha, "offset": offset, "offset_text": offset_text}


def cyl(radius, length, xyz, axis, color):
    return {"kind": "cylinder", "radius": radius, "length": length, "xyz": xyz, "axis": axis, "color": color}


def sph(radius, xyz, color, visual_only=False):
    return {"kind": "sphere", "radius": radius, "xyz": xyz, "color": color, "visual_only": visual_only}


def box(size, xyz, color):
    return {"kind": "box", "size": size, "xyz": xyz, "color": color, "rpy": (0.0, 0.0, 0.0)}


DEG = PI / 180.0

# ----------------------------------------------------------------------------- NTU-like 3-1-2 arm
NTU_DYN = [  # theory section 3.3, CoM and inertia in D-H frame i
    {"m": 1.0, "c": (0.0, 0.0, 0.0), "I": (0.002, 0.002, 0.002)},
    {"m": 1.0, "c": (0.0, 0.0, 0.05), "I": (0.002, 0.002, 0.002)},
    {"m": 2.0, "c": (0.0, 0.1692, 0.0), "I": (0.0187, 0.0016, 0.0187)},
    {"m": 0.5, "c": (0.0, 0.0, 0.03), "I": (0.0005, 0.0005, 0.0005)},
    {"m": 1.2, "c": (0.0, 0.1425, 0.0), "I": (0.0069, 0.0007, 0.0069)},
    {"m": 0.4, "c": (-0.05, 0.0, 0.0), "I": (0.0002, 0.0005, 0.0005)},
]
for k, name in enumerate(["shoulder pitch housing", "shoulder roll housing", "upper arm",
                          "elbow bracket", "forearm", "hand/tool"]):
    NTU_DYN[k]["comment"] = (f"{name}: theory 3.3 (STAND-IN). CoM/inertia given in D-H frame "
                             f"{k + 1}; origin = Tz(d{k + 1})Tx(a{k + 1})Rx(alpha{k + 1}) applied")

NTU_LIMITS = [
    (-180 * DEG, 180 * DEG, 3.0, 40.0),
    (-135 * DEG, 135 * DEG, 3.0, 40.0),
    (-180 * DEG, 180 * DEG, 3.0, 20.0),
    (-150 * DEG, 0.0, 3.0, 20.0),
    (-180 * DEG, 180 * DEG, 3.0, 5.0),
    (-90 * DEG, 90 * DEG, 3.0, 5.0),
]


def ntu_spec(a3, a4, name, variant_text):
    dh_rows = [
        dh(0.0, 0.0, -PI / 2),
        dh(0.0, 0.0, PI / 2),
        dh(0.30, a3, -PI / 2),
        dh(0.0, a4, PI / 2),
        dh(0.25, 0.0, -PI / 2),
        dh(0.0, 0.10, 0.0, -PI / 2, "-pi/2"),
    ]
    header = f"""
NTU-like 6-DOF 3-1-2 anthropomorphic (left) arm, {variant_text}.
STAND-IN numbers from docs/theory.md section 3.3 (the published NTU arm parameters were not
available). Standard D-H, d = (0, 0, 0.30, 0, 0.25, 0), a = (0, 0, {a3}, {a4}, 0, 0.10),
alpha = (-pi/2, pi/2, -pi/2, pi/2, -pi/2, 0), offset6 = -pi/2 (folded into joint6's origin),
so the URDF joint angles ARE the q of theory.
Frames: world is z-up (gravity -z). base = D-H frame 0: x0 = world +x (forward),
y0 = world -z (down), z0 = world +y (lateral). Gravity is (0, +9.81, 0) in frame 0.
link<i> = D-H frame (i-1) * Rz(theta_i) (mid-frame); tool = D-H frame 6 (hand tip).
Generated by robots/gen_urdfs.py; verified by robots/check_dh.py.
"""
    link_shapes = [
        # link1: z = joint-1 axis (z0); small shoulder housing
        [cyl(0.035, 0.05, (0.0, 0.0, -0.01), "z", "dark_grey")],
        # link2: z = joint-2 axis (z1); the upper arm leaves along -y of this frame
        [cyl(0.03, 0.06, (0.0, -0.04, 0.0), "y", "blue")],
        # link3: z = upper-arm axis (z2); elbow at (a3, 0, 0.30)
        [cyl(0.035, 0.19, (0.0, 0.0, 0.17), "z", "orange")],
        # link4: z = elbow axis (z3); forearm leaves along -y from (a4, 0, 0)
        [cyl(0.035, 0.07, (0.0, 0.0, 0.0), "z", "grey")],
        # link5: z = forearm axis (z4); wrist centre at (0, 0, 0.25)
        [cyl(0.03, 0.175, (0.0, 0.0, 0.1275), "z", "orange")],
        # link6: z = wrist-pitch axis (z5); hand along +x to the tip at (0.10, 0, 0)
        [cyl(0.025, 0.05, (0.0, 0.0, 0.0), "z", "grey"),
         box((0.075, 0.05, 0.02), (0.0625, 0.0, 0.0), "light")],
    ]
    return {
        "name": name,
        "header": header,
        "world_to_base_rpy": (-PI / 2, 0.0, 0.0),
        "dh": dh_rows,
        "dyn": NTU_DYN,
        "limits": NTU_LIMITS,
        # shoulder mount on the torso side (-z0 is towards the torso)
        "base_shapes": [cyl(0.04, 0.06, (0.0, 0.0, -0.07), "z", "dark_grey")],
        "link_shapes": link_shapes,
        "tool_shapes": [sph(0.008, (0.0, 0.0, 0.0), "red", visual_only=True)],
    }


# ----------------------------------------------------------------------------- PUMA 560
PUMA_DYN = [  # Corke RTB mdl_puma560 (standard D-H); CoM 'r' and inertia 'I' in D-H frame i
    {"m": 1.0, "c": (0.0, 0.0, 0.0), "I": (0.2, 0.35, 0.2),
     "comment": "STAND-IN: source has m1 = 0 and I1 = [0, 0.35, 0] (frame-1 axes; y1 = joint-1 axis). "
                "m1 = 1 kg at the frame-1 origin (on the joint-1 axis) and Ixx = Izz = 0.2 added "
                "so the tensor is physical; none of these enter M(q) or g(q), only Iyy = 0.35 does"},
    {"m": 17.4, "c": (-0.3638, 0.006, 0.2275), "I": (0.13, 0.524, 0.539),
     "comment": "Corke mdl_puma560 link 2 (Armstrong, Khatib & Burdick 1986 data), D-H frame 2"},
    {"m": 4.8, "c": (-0.0203, -0.0141, 0.070), "I": (0.066, 0.078, 0.0125),
     "comment": "Corke mdl_puma560 link 3, D-H frame 3"},
    {"m": 0.82, "c": (0.0, 0.019, 0.0), "I": (1.8e-3, 1.3e-3, 1.8e-3),
     "comment": "Corke mdl_puma560 link 4, D-H frame 4"},
    {"m": 0.34, "c": (0.0, 0.0, 0.0), "I": (0.3e-3, 0.4e-3, 0.3e-3),
     "comment": "Corke mdl_puma560 link 5, D-H frame 5"},
    {"m": 0.09, "c": (0.0, 0.0, 0.032), "I": (0.15e-3, 0.15e-3, 0.04e-3),
     "comment": "Corke mdl_puma560 link 6, D-H frame 6"},
]

# qlim from Corke (deg); velocity/effort are documented STAND-INs (see puma560/README.md)
PUMA_LIMITS = [
    (-160 * DEG, 160 * DEG, 2.0, 100.0),
    (-45 * DEG, 225 * DEG, 2.0, 190.0),
    (-225 * DEG, 45 * DEG, 2.0, 90.0),
    (-110 * DEG, 170 * DEG, 4.0, 25.0),
    (-100 * DEG, 100 * DEG, 4.0, 20.0),
    (-266 * DEG, 266 * DEG, 4.0, 20.0),
]


def puma_spec():
    dh_rows = [
        dh(0.0, 0.0, PI / 2),
        dh(0.0, 0.4318, 0.0),
        dh(0.15005, 0.0203, -PI / 2),
        dh(0.4318, 0.0, PI / 2),
        dh(0.0, 0.0, -PI / 2),
        dh(0.0, 0.0, 0.0),
    ]
    header = """
Unimation PUMA 560, standard D-H table of Corke's Robotics Toolbox (mdl_puma560):
d = (0, 0, 0.15005, 0.4318, 0, 0), a = (0, 0.4318, 0.0203, 0, 0, 0),
alpha = (pi/2, 0, -pi/2, pi/2, -pi/2, 0), all offsets 0. Dynamics: Armstrong, Khatib & Burdick
1986 as tabulated in mdl_puma560 (motor inertia, gearing and friction NOT included).
Link-1 mass is a documented STAND-IN (source: 0). Velocity/effort limits are STAND-INs.
base = D-H frame 0 (at the shoulder, z0 up, the pedestal below it); world -> base is identity.
link<i> = D-H frame (i-1) * Rz(q_i) (mid-frame); tool = D-H frame 6 (wrist centre, no flange offset).
Generated by robots/gen_urdfs.py; verified by robots/check_dh.py.
"""
    link_shapes = [
        # link1: z = joint-1 axis; column top + shoulder housing along the joint-2 axis (-y here)
        [cyl(0.08, 0.2, (0.0, 0.0, -0.03), "z", "grey"),
         cyl(0.07, 0.11, (0.0, -0.135, 0.0), "y", "grey")],
        # link2: z = joint-2 axis; upper arm runs along +x to the elbow at (0.4318, 0, 0),
        # sitting at z ~ 0.2275 (its CoM offset), outboard of the forearm plane z = 0.15005
        [box((0.62, 0.10, 0.06), (0.19, 0.0, 0.2275), "blue")],
        # link3: z = joint-3 axis; forearm along +y at x = 0.0203, z = 0.15005
        [cyl(0.055, 0.08, (0.0, 0.0, 0.15005), "z", "grey"),
         cyl(0.04, 0.355, (0.0203, 0.1675, 0.15005), "y", "blue")],
        # link4: z = forearm axis (z3); wrist centre at (0, 0, 0.4318)
        [cyl(0.04, 0.045, (0.0, 0.0, 0.3725), "z", "grey")],
        # link5: z = wrist-pitch axis (z4)
        [cyl(0.035, 0.06, (0.0, 0.0, 0.0), "z", "grey")],
        # link6: z = flange axis (z5)
        [cyl(0.03, 0.03, (0.0, 0.0, 0.055), "z", "dark_grey")],
    ]
    return upright_spec("puma560", header, dh_rows, PUMA_DYN, PUMA_LIMITS,
                        cyl(0.08, 0.5, (0.0, 0.0, -0.38), "z", "dark_grey"), link_shapes)


def upright_spec(name, header, dh_rows, dyn, limits, base_shape, link_shapes):
    """A D-H robot standing on z0 = world z (world -> base identity), a red tool marker."""
    return {
        "name": name,
        "header": header,
        "world_to_base_rpy": (0.0, 0.0, 0.0),
        "dh": dh_rows,
        "dyn": dyn,
        "limits": limits,
        "base_shapes": [base_shape],
        "link_shapes": link_shapes,
        "tool_shapes": [sph(0.01, (0.0, 0.0, 0.0), "red", visual_only=True)],
    }



# ----------------------------------------------------------------------------- A-arm stand-in
# STAND-IN numbers throughout (ours): the geometry class of the A-arm of Tsumaki, Kotera,
# Nenchev and Uchiyama (1997) (joints 2, 3, 4 parallel, a non-spherical wrist offset d5), with
# det J = a2 a3 phi s3 s5, phi = a1 + a2 c2 + a3 c23 - d5 s234 (the paper's factorisation).
AARM_DYN = [
    {"m": 2.0, "c": (0.0, 0.0, 0.0), "I": (0.01, 0.01, 0.01), "comment": "STAND-IN"},
    {"m": 2.0, "c": (-0.2, 0.0, 0.0), "I": (0.005, 0.03, 0.03), "comment": "STAND-IN"},
    {"m": 1.5, "c": (-0.175, 0.0, 0.0), "I": (0.004, 0.02, 0.02), "comment": "STAND-IN"},
    {"m": 0.6, "c": (0.0, 0.0, 0.0), "I": (0.001, 0.001, 0.001), "comment": "STAND-IN"},
    {"m": 0.5, "c": (0.0, 0.0, 0.0), "I": (0.001, 0.001, 0.001), "comment": "STAND-IN"},
    {"m": 0.2, "c": (0.0, 0.0, -0.02), "I": (2e-4, 2e-4, 2e-4), "comment": "STAND-IN"},
]

# the elbow cannot stretch (the paper: A-arm's hardware limits keep it off s3 = 0)
AARM_LIMITS = [
    (-180 * DEG, 180 * DEG, 3.0, 60.0),
    (-180 * DEG, 180 * DEG, 3.0, 60.0),
    (15 * DEG, 165 * DEG, 3.0, 40.0),
    (-180 * DEG, 180 * DEG, 3.0, 10.0),
    (-180 * DEG, 180 * DEG, 3.0, 10.0),
    (-180 * DEG, 180 * DEG, 3.0, 5.0),
]


def aarm_spec():
    dh_rows = [
        dh(0.30, 0.10, PI / 2),
        dh(0.0, 0.40, 0.0),
        dh(0.0, 0.35, 0.0),
        dh(0.0, 0.0, -PI / 2),
        dh(0.10, 0.0, PI / 2),
        dh(0.08, 0.0, 0.0),
    ]
    header = """
A-arm stand-in: the kinematic class of the A-arm of Tsumaki, Kotera, Nenchev and Uchiyama
(1997), "Singularity-consistent inverse kinematics of a 6 D.O.F. manipulator with a non-spherical
wrist". STAND-IN numbers (ours, not the paper's): standard D-H d = (0.30, 0, 0, 0, 0.10, 0.08),
a = (0.10, 0.40, 0.35, 0, 0, 0), alpha = (pi/2, 0, 0, -pi/2, pi/2, 0), all offsets 0.
det J = a2 a3 phi s3 s5 with phi = a1 + a2 c2 + a3 c23 - d5 s234 (shoulder), s3 (elbow, kept
off by the joint-3 limits [15, 165] deg), s5 (wrist). Masses, inertias, limits: STAND-INs.
base = D-H frame 0 (z0 up); world -> base is identity.
link<i> = D-H frame (i-1) * Rz(q_i) (mid-frame); tool = D-H frame 6.
Generated by robots/gen_urdfs.py.
"""
    link_shapes = [
        [cyl(0.06, 0.3, (0.0, 0.0, 0.15), "z", "grey")],
        [box((0.40, 0.06, 0.06), (0.20, 0.0, 0.0), "blue")],
        [box((0.35, 0.05, 0.05), (0.175, 0.0, 0.0), "blue")],
        [cyl(0.035, 0.06, (0.0, 0.0, 0.0), "z", "grey")],
        [cyl(0.03, 0.1, (0.0, 0.0, 0.05), "z", "grey")],
        [cyl(0.025, 0.08, (0.0, 0.0, 0.04), "z", "dark_grey")],
    ]
    return upright_spec("a_arm", header, dh_rows, AARM_DYN, AARM_LIMITS,
                        cyl(0.08, 0.1, (0.0, 0.0, -0.05), "z", "dark_grey"), link_shapes)


# ----------------------------------------------------------------------------- planar 3R
def planar_3r():
    lines = ['<?xml version="1.0"?>', '<robot name="planar_3r">']
    header = """
Planar 3R arm of theory section 11 (Mamunuzzaman and Mareczek (2023)): l1 = l2 = l3 = 1 m, all joints about world z,
arm along +x at q = 0 (this is the standard D-H table a = (1, 1, 1), alpha = d = 0, offsets 0, in
the same mid-frame construction as the other robots, with base = world).
Masses are STAND-INs: 1 kg per link, CoM at mid-link, thin rod of radius 0.025 m.
The arm moves in the horizontal plane, so gravity (-z) produces no joint torque.
Generated by robots/gen_urdfs.py; verified by robots/check_dh.py.
"""
    for line in header.strip("\n").split("\n"):
        lines.append(f"  <!-- {line} -->")
    lines.append("")
    lines.append('  <link name="world">')
    lines += shapes_xml([cyl(0.06, 0.04, (0.0, 0.0, -0.04), "z", "dark_grey")], "    ")
    lines.append("  </link>")
    m, l, r = 1.0, 1.0, 0.025
    i_axial = round(0.5 * m * r * r, 15)
    i_trans = m * l * l / 12.0 + 0.25 * m * r * r
    colors = ["blue", "orange", "green"]
    for i in range(1, 4):
        parent = "world" if i == 1 else f"link{i - 1}"
        x = 0.0 if i == 1 else 1.0
        lines.append("")
        lines.append(f'  <joint name="joint{i}" type="continuous">')
        lines.append(f'    <parent link="{parent}"/>')
        lines.append(f'    <child link="link{i}"/>')
        lines.append(f'    <origin xyz="{fmt(x)} 0 0" rpy="0 0 0"/>')
        lines.append('    <axis xyz="0 0 1"/>')
        lines.append('    <limit velocity="3" effort="50"/>')
        lines.append("  </joint>")
        lines.append("")
        lines.append(f'  <link name="link{i}">')
        lines.append("    <inertial>")
        lines.append("      <!-- STAND-IN: 1 kg rod, CoM mid-link, radius 0.025 m -->")
        lines.append('      <origin xyz="0.5 0 0" rpy="0 0 0"/>')
        lines.append('      <mass value="1"/>')
        lines.append(f'      <inertia ixx="{fmt(i_axial)}" ixy="0" ixz="0" iyy="{fmt(i_trans)}" '
                     f'iyz="0" izz="{fmt(i_trans)}"/>')
        lines.append("    </inertial>")
        lines += shapes_xml([
            cyl(0.04, 0.05, (0.0, 0.0, 0.0), "z", "grey"),
            cyl(r, 0.84, (0.5, 0.0, 0.0), "x", colors[i - 1]),
        ], "    ")
        lines.append("  </link>")
    lines.append("")
    lines.append('  <joint name="tool_joint" type="fixed">')
    lines.append('    <parent link="link3"/>')
    lines.append('    <child link="tool"/>')
    lines.append('    <origin xyz="1 0 0" rpy="0 0 0"/>')
    lines.append("  </joint>")
    lines.append("")
    lines.append('  <link name="tool">')
    lines += shapes_xml([sph(0.03, (0.0, 0.0, 0.0), "red", visual_only=True)], "    ", with_collision=False)
    lines.append("  </link>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def write(rel, text):
    path = os.path.join(HERE, rel)
    with open(path, "w") as f:
        f.write(text)
    print("wrote", path)


def main():
    write("ntu_arm/ntu_arm.urdf",
          build_dh_robot(ntu_spec(0.012, 0.010, "ntu_arm", "offset variant a3 = 0.012 m, a4 = 0.010 m")))
    write("ntu_arm/ntu_arm_ideal.urdf",
          build_dh_robot(ntu_spec(0.0, 0.0, "ntu_arm_ideal", "ideal variant a3 = a4 = 0")))
    write("puma560/puma560.urdf", build_dh_robot(puma_spec()))
    write("a_arm/a_arm.urdf", build_dh_robot(aarm_spec()))
    write("planar_3r/planar_3r.urdf", planar_3r())


if __name__ == "__main__":
    main()
