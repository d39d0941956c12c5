#!/usr/bin/env python3
"""Verify the robot URDFs under robots/ against independent D-H tables and theory numbers.

Usage (from the workspace root; needs numpy):
    python3 robots/check_dh.py            # all robots, exit code 1 on any failure
    python3 robots/check_dh.py -v         # also print more numbers

What is checked, per robot (everything is derived from the URDF text with xml.etree; the D-H and
inertial tables below are typed in independently of robots/gen_urdfs.py):
  * structure: a single chain `world` -> ... -> `tool`, every moving link has mass > 0, a
    physically valid inertia (positive, triangle inequality), a <visual> with a coloured material and
    a <collision>; no empty <geometry>; no <dynamics>; limits present;
  * FK of `tool` relative to `base` (URDF: compose origins and joint rotations) equals the direct
    D-H product A_1 ... A_n at 200 random q (max |dT| < 1e-12);
  * the geometric Jacobian (linear rows first, frame 0), the mass matrix
    M = sum m Jv^T Jv + Jw^T R I R^T Jw and g(q) = -sum m Jv^T g0 built from the URDF inertials equal
    the same quantities built from the D-H frame-i tables at 200 random q;
  * reference numbers from docs/theory.md section 12 (NTU-like arm, planar 3R) and from
    Corke's Robotics Toolbox book for the PUMA 560;
  * optional: if Pinocchio is importable (`pip install pin`), the same FK/J/M/g from Pinocchio's own
    URDF parser (an independent reading of origins, rpy and rotated inertials).
"""

import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
PI = math.pi
DEG = PI / 180.0
VERBOSE = "-v" in sys.argv

FAILURES = []


def check(name, ok, detail=""):
    status = "PASS" if ok else "FAIL"
    print(f"  [{status}] {name}" + (f"  {detail}" if detail else ""))
    if not ok:
        FAILURES.append(name)


# ----------------------------------------------------------------------------- transforms
def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def homog(r, p):
    t = np.eye(4)
    t[:3, :3] = r
    t[:3, 3] = p
    return t


def rpy_matrix(r, p, y):
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def axis_angle(axis, q):
    k = np.asarray(axis, float)
    k = k / np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(q) * kx + (1 - math.cos(q)) * kx @ kx


def dh_a(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d],
                     [0, 0, 0, 1.0]])


# ----------------------------------------------------------------------------- URDF parsing
def parse_floats(s, n):
    vals = [float(v) for v in s.split()]
    assert len(vals) == n, s
    return vals


def parse_origin(el):
    o = el.find("origin") if el is not None else None
    xyz = parse_floats(o.get("xyz", "0 0 0"), 3) if o is not None else [0.0] * 3
    rpy = parse_floats(o.get("rpy", "0 0 0"), 3) if o is not None else [0.0] * 3
    return homog(rpy_matrix(*rpy), xyz)


class Urdf:
    def __init__(self, path):
        self.path = path
        self.root = ET.parse(path).getroot()
        self.links = {l.get("name"): l for l in self.root.findall("link")}
        self.joints = {j.get("name"): j for j in self.root.findall("joint")}
        self.parent_joint = {}  # child link -> joint element
        for j in self.joints.values():
            child = j.find("child").get("link")
            assert child not in self.parent_joint, f"link {child} has two parents"
            self.parent_joint[child] = j

    def chain(self, root, tip):
        """Joints from root to tip (in order)."""
        out, link = [], tip
        while link != root:
            j = self.parent_joint[link]
            out.append(j)
            link = j.find("parent").get("link")
        return out[::-1]

    def moving_joints(self, chain):
        return [j for j in chain if j.get("type") in ("revolute", "continuous")]

    def fk(self, root, q, tip="tool"):
        """Return (T_root_tip, frames) where frames[link] = T_root_link and joint axes/origins."""
        chain = self.chain(root, tip)
        t = np.eye(4)
        frames = {root: t.copy()}
        axes = []  # (joint name, axis in root frame, point on axis in root frame)
        k = 0
        for j in chain:
            t = t @ parse_origin(j)
            jt = j.get("type")
            if jt in ("revolute", "continuous"):
                ax_el = j.find("axis")
                axis = parse_floats(ax_el.get("xyz"), 3) if ax_el is not None else [1.0, 0.0, 0.0]
                axes.append((j.get("name"), t[:3, :3] @ (np.array(axis) / np.linalg.norm(axis)), t[:3, 3].copy()))
                t = t @ homog(axis_angle(axis, q[k]), [0, 0, 0])
                k += 1
            elif jt != "fixed":
                raise ValueError(f"unsupported joint type {jt}")
            frames[j.find("child").get("link")] = t.copy()
        assert k == len(q)
        return t, frames, axes

    def inertials(self):
        """link -> (m, T_link_com, I_com) for links with an <inertial>."""
        out = {}
        for name, l in self.links.items():
            inn = l.find("inertial")
            if inn is None:
                continue
            m = float(inn.find("mass").get("value"))
            i = inn.find("inertia")
            g = lambda k: float(i.get(k, "0"))
            tensor = np.array([[g("ixx"), g("ixy"), g("ixz")],
                               [g("ixy"), g("iyy"), g("iyz")],
                               [g("ixz"), g("iyz"), g("izz")]])
            out[name] = (m, parse_origin(inn), tensor)
        return out


# ----------------------------------------------------------------------------- kinematics / dynamics
def geometric_jacobian(axes, p_e):
    n = len(axes)
    jac = np.zeros((6, n))
    for k, (_, z, o) in enumerate(axes):
        jac[:3, k] = np.cross(z, p_e - o)
        jac[3:, k] = z
    return jac


def dynamics_from_bodies(axes, bodies, g0):
    """bodies: list of (m, p_c, R_c I R_c^T, index of last joint that moves the body)."""
    n = len(axes)
    mass = np.zeros((n, n))
    grav = np.zeros(n)
    for m, pc, iw, last in bodies:
        jv = np.zeros((3, n))
        jw = np.zeros((3, n))
        for k in range(last + 1):
            _, z, o = axes[k]
            jv[:, k] = np.cross(z, pc - o)
            jw[:, k] = z
        mass += m * jv.T @ jv + jw.T @ iw @ jw
        grav += -m * jv.T @ g0
    return mass, grav


def urdf_model(u, base, q, g0):
    """FK, Jacobian, M, g from the URDF alone (all in the `base` frame)."""
    t, frames, axes = u.fk(base, q)
    jac = geometric_jacobian(axes, t[:3, 3])
    # which joint index moves each link: walk the chain
    chain = u.chain(base, "tool")
    link_last_joint = {}
    k = -1
    for j in chain:
        if j.get("type") in ("revolute", "continuous"):
            k += 1
        link_last_joint[j.find("child").get("link")] = k
    bodies = []
    for name, (m, t_lc, inertia) in u.inertials().items():
        if name not in frames or link_last_joint.get(name, -1) < 0:
            continue  # fixed to the base: no effect on M or g
        t_c = frames[name] @ t_lc
        r = t_c[:3, :3]
        bodies.append((m, t_c[:3, 3], r @ inertia @ r.T, link_last_joint[name]))
    mass, grav = dynamics_from_bodies(axes, bodies, g0)
    return t, jac, mass, grav


def dh_model(table, dyn, q, g0):
    """Same quantities computed directly from the D-H table and frame-i inertial tables."""
    t = np.eye(4)
    axes, bodies = [], []
    for k, (d, a, alpha, off) in enumerate(table):
        axes.append((f"j{k + 1}", t[:3, 2].copy(), t[:3, 3].copy()))
        t = t @ dh_a(q[k] + off, d, a, alpha)
        if dyn is not None:
            m, c, idiag = dyn[k]
            r = t[:3, :3]
            bodies.append((m, t[:3, :3] @ np.array(c) + t[:3, 3], r @ np.diag(idiag) @ r.T, k))
    jac = geometric_jacobian(axes, t[:3, 3])
    mass, grav = dynamics_from_bodies(axes, bodies, g0) if dyn is not None else (None, None)
    return t, jac, mass, grav


# ----------------------------------------------------------------------------- structure lint
def lint(u, root_name, moving_links, known_non_triangle=()):
    """known_non_triangle: links whose (source-verbatim) inertia is allowed to violate the
    triangle inequality; reported as WARN instead of FAIL."""
    r = u.root
    names = [l.get("name") for l in r.findall("link")]
    check("root link is `world`", "world" in names and "world" not in u.parent_joint)
    roots = [n for n in names if n not in u.parent_joint]
    check("single root", roots == ["world"], str(roots))
    check("has `tool` link", "tool" in names)
    check("no <dynamics> tags", not r.findall(".//dynamics"))
    check("no mesh geometry", not r.findall(".//mesh"))
    empty = [g for g in r.findall(".//geometry") if len(list(g)) != 1]
    check("no empty/multiple <geometry> blocks", not empty)
    for ln in moving_links:
        l = u.links[ln]
        inn = l.find("inertial")
        ok = inn is not None
        m = float(inn.find("mass").get("value")) if ok else 0.0
        ev_ok = tri_ok = False
        if ok:
            i = inn.find("inertia")
            d = [float(i.get(k)) for k in ("ixx", "iyy", "izz")]
            ev = np.linalg.eigvalsh(np.array([[d[0], float(i.get("ixy")), float(i.get("ixz"))],
                                              [float(i.get("ixy")), d[1], float(i.get("iyz"))],
                                              [float(i.get("ixz")), float(i.get("iyz")), d[2]]]))
            ev_ok = ev.min() > 0
            tri_ok = ev[0] + ev[1] >= ev[2] - 1e-15
        vis = l.findall("visual")
        col = l.findall("collision")
        mat_ok = all(v.find("material") is not None and v.find("material/color") is not None for v in vis)
        if not tri_ok and ln in known_non_triangle:
            print(f"  [WARN] {ln}: inertia violates the triangle inequality (kept verbatim from the "
                  f"source, see README)  principal moments {np.array2string(ev, precision=4)}")
            tri_ok = True
        check(f"{ln}: mass>0, inertia PD + triangle, visual+material, collision",
              ok and m > 0 and ev_ok and tri_ok and vis and mat_ok and col,
              f"m={m}")
    for j in u.joints.values():
        if j.get("type") == "revolute":
            lim = j.find("limit")
            good = lim is not None and all(lim.get(k) is not None for k in ("lower", "upper", "velocity", "effort"))
            check(f"{j.get('name')}: <limit lower upper velocity effort>", good)


def limits(u, chain):
    out = []
    for j in u.moving_joints(chain):
        lim = j.find("limit")
        # continuous joints have no position limits
        lo = float(lim.get("lower")) if lim.get("lower") is not None else -float("inf")
        hi = float(lim.get("upper")) if lim.get("upper") is not None else float("inf")
        out.append((lo, hi, float(lim.get("velocity")), float(lim.get("effort"))))
    return out


def world_gravity_in_base(u, base):
    """Gravity (0, 0, -9.81) in `world`, expressed in `base`."""
    if base == "world":
        return np.array([0.0, 0.0, -9.81])
    t = np.eye(4)
    for j in u.chain("world", base):
        assert j.get("type") == "fixed"
        t = t @ parse_origin(j)
    return t[:3, :3].T @ np.array([0.0, 0.0, -9.81])


def compare_random(u, base, table, dyn, g0, rng, n=200):
    nq = len(table)
    e_fk = e_j = e_m = e_g = 0.0
    for _ in range(n):
        q = rng.uniform(-PI, PI, nq)
        tu, ju, mu, gu = urdf_model(u, base, q, g0)
        td, jd, md, gd = dh_model(table, dyn, q, g0)
        e_fk = max(e_fk, np.abs(tu - td).max())
        e_j = max(e_j, np.abs(ju - jd).max())
        if dyn is not None:
            e_m = max(e_m, np.abs(mu - md).max())
            e_g = max(e_g, np.abs(gu - gd).max())
    check(f"FK(tool wrt base) URDF == D-H product, {n} random q", e_fk < 1e-12, f"max err {e_fk:.2e}")
    check(f"geometric J URDF == D-H, {n} random q", e_j < 1e-12, f"max err {e_j:.2e}")
    if dyn is not None:
        check(f"M(q) URDF inertials == D-H frame-i table, {n} random q", e_m < 1e-12, f"max err {e_m:.2e}")
        check(f"g(q) URDF inertials == D-H frame-i table, {n} random q", e_g < 1e-12, f"max err {e_g:.2e}")


def close(name, got, want, tol):
    got = np.asarray(got, float)
    want = np.asarray(want, float)
    err = np.abs(got - want).max()
    shown = np.array2string(got.ravel(), precision=7, suppress_small=True, max_line_width=10_000)
    check(name, err <= tol, f"got {shown}{' (row-major)' if got.ndim > 1 else ''}  (max err {err:.1e})")


# ----------------------------------------------------------------------------- robot tables
# (d, a, alpha, offset) per joint, standard D-H
def ntu_table(a3, a4):
    return [(0.0, 0.0, -PI / 2, 0.0),
            (0.0, 0.0, PI / 2, 0.0),
            (0.30, a3, -PI / 2, 0.0),
            (0.0, a4, PI / 2, 0.0),
            (0.25, 0.0, -PI / 2, 0.0),
            (0.0, 0.10, 0.0, -PI / 2)]


# (m, CoM in frame i, diag inertia in frame i) -- theory 3.3
NTU_DYN = [(1.0, (0, 0, 0), (0.002, 0.002, 0.002)),
           (1.0, (0, 0, 0.05), (0.002, 0.002, 0.002)),
           (2.0, (0, 0.1692, 0), (0.0187, 0.0016, 0.0187)),
           (0.5, (0, 0, 0.03), (0.0005, 0.0005, 0.0005)),
           (1.2, (0, 0.1425, 0), (0.0069, 0.0007, 0.0069)),
           (0.4, (-0.05, 0, 0), (0.0002, 0.0005, 0.0005))]
NTU_LIMITS = [(-PI, PI, 3, 40), (-135 * DEG, 135 * DEG, 3, 40), (-PI, PI, 3, 20),
              (-150 * DEG, 0.0, 3, 20), (-PI, PI, 3, 5), (-PI / 2, PI / 2, 3, 5)]

PUMA_TABLE = [(0.0, 0.0, PI / 2, 0.0),
              (0.0, 0.4318, 0.0, 0.0),
              (0.15005, 0.0203, -PI / 2, 0.0),
              (0.4318, 0.0, PI / 2, 0.0),
              (0.0, 0.0, -PI / 2, 0.0),
              (0.0, 0.0, 0.0, 0.0)]
# Corke mdl_puma560 (link 1: stand-in m = 1 kg on the axis, Ixx = Izz = 0.2 added)
PUMA_DYN = [(1.0, (0, 0, 0), (0.2, 0.35, 0.2)),
            (17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539)),
            (4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.078, 0.0125)),
            (0.82, (0, 0.019, 0), (1.8e-3, 1.3e-3, 1.8e-3)),
            (0.34, (0, 0, 0), (0.3e-3, 0.4e-3, 0.3e-3)),
            (0.09, (0, 0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3))]
PUMA_QLIM_DEG = [(-160, 160), (-45, 225), (-225, 45), (-110, 170), (-100, 100), (-266, 266)]

PLANAR_TABLE = [(0.0, 1.0, 0.0, 0.0)] * 3
_r = 0.025
PLANAR_DYN = [(1.0, (-0.5, 0, 0), (0.5 * _r * _r, 1 / 12 + 0.25 * _r * _r, 1 / 12 + 0.25 * _r * _r))] * 3


def pinocchio_crosscheck(path, base, nq, rng, n=200):
    """Optional: load the URDF with Pinocchio (an independent URDF parser) and compare FK, J, M, g."""
    try:
        import pinocchio as pin
    except ImportError:
        print("  [SKIP] pinocchio not installed (pip install pin) -- optional cross-check")
        return
    u = Urdf(path)
    g0 = world_gravity_in_base(u, base)
    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    check("pinocchio: joint order joint1..jointN",
          [model.names[i] for i in range(1, model.njoints)] == [f"joint{i}" for i in range(1, nq + 1)])
    fb, ft = (model.getFrameId(base) if base != "world" else None), model.getFrameId("tool")
    e = 0.0
    def to_pin(th):
        # continuous joints have nq = 2 in Pinocchio: (cos, sin)
        out = pin.neutral(model)
        for jid in range(1, model.njoints):
            jm = model.joints[jid]
            if jm.nq == 2:
                out[jm.idx_q:jm.idx_q + 2] = [np.cos(th[jm.idx_v]), np.sin(th[jm.idx_v])]
            else:
                out[jm.idx_q] = th[jm.idx_v]
        return out

    for _ in range(n):
        q = rng.uniform(-PI, PI, nq)
        qp = to_pin(q)
        pin.forwardKinematics(model, data, qp)
        pin.updateFramePlacements(model, data)
        t_wb = data.oMf[fb] if fb is not None else pin.SE3.Identity()
        t_bt = (t_wb.inverse() * data.oMf[ft]).homogeneous
        jw = pin.computeFrameJacobian(model, data, qp, ft, pin.LOCAL_WORLD_ALIGNED)
        r = t_wb.rotation
        jb = np.vstack([r.T @ jw[:3], r.T @ jw[3:]])
        mp = pin.crba(model, data, qp)
        mp = np.triu(mp) + np.triu(mp, 1).T
        gp = pin.computeGeneralizedGravity(model, data, qp)
        tu, ju, mu, gu = urdf_model(u, base, q, g0)
        e = max(e, np.abs(t_bt - tu).max(), np.abs(jb - ju).max(), np.abs(mp - mu).max(), np.abs(gp - gu).max())
    check(f"pinocchio {pin.__version__}: FK, J, M, g == this script's URDF model, {n} random q", e < 1e-10,
          f"max err {e:.1e}")


def fmt_vec(v, p=6):
    return "(" + ", ".join(f"{x:.{p}f}" for x in v) + ")"


# ----------------------------------------------------------------------------- per-robot checks
def check_ntu(path, a3, a4, ideal, rng):
    print(f"\n== {os.path.relpath(path, HERE)} ==")
    u = Urdf(path)
    links = [f"link{i}" for i in range(1, 7)]
    lint(u, "world", links)
    chain = u.chain("base", "tool")
    check("chain base->tool: joint1..joint6 + tool_joint",
          [j.get("name") for j in chain] == [f"joint{i}" for i in range(1, 7)] + ["tool_joint"])
    lim = limits(u, chain)
    check("limits == theory 3.3", np.allclose(lim, NTU_LIMITS, atol=1e-15, rtol=0))
    g0 = world_gravity_in_base(u, "base")
    close("gravity in frame 0 (from world_to_base) == (0, +9.81, 0)", g0, [0, 9.81, 0], 1e-12)
    t_wb = parse_origin(u.joints["world_to_base"])
    close("world_to_base: x0=+x_w, y0=-z_w, z0=+y_w (columns)", t_wb[:3, :3],
          [[1, 0, 0], [0, 0, 1], [0, -1, 0]], 1e-15)
    table = ntu_table(a3, a4)
    compare_random(u, "base", table, NTU_DYN, g0, rng)

    q0 = np.zeros(6)
    t, jac, mass, grav = urdf_model(u, "base", q0, g0)
    print(f"  q = 0: EE p = {fmt_vec(t[:3, 3])}, EE x-axis = {fmt_vec(t[:3, 0])}")
    if ideal:
        close("q=0: EE p == (0, 0, 0.65)", t[:3, 3], [0, 0, 0.65], 1e-12)
        close("q=0: EE x-axis == (0, 0, 1)", t[:3, 0], [0, 0, 1], 1e-12)
        close("q=0: sigma(J) == (1.849875, 1.732051, 0.364639, 0, 0, 0)",
              np.linalg.svd(jac, compute_uv=False), [1.849875, 1.732051, 0.364639, 0, 0, 0], 1e-6)
        close("q=0: M22, M24 == 0.46303, 0.13742", [mass[1, 1], mass[1, 3]], [0.46303, 0.13742], 6e-6)
        _, frames, axes = u.fk("base", q0)
        close("q=0: elbow, wrist origins == (0,0,0.30), (0,0,0.55)",
              [frames["link4"][:3, 3], frames["link6"][:3, 3]], [[0, 0, 0.30], [0, 0, 0.55]], 1e-12)

    qg = np.array([0.3, 0.7, -0.4, -1.2, 0.5, 0.2])
    t, jac, mass, grav = urdf_model(u, "base", qg, g0)
    det = np.linalg.det(jac)
    print(f"  q = {tuple(float(x) for x in qg)}:")
    print(f"    EE p = {fmt_vec(t[:3, 3])}")
    for r in range(3):
        print(f"    R row {r + 1} = {fmt_vec(t[r, :3])}")
    print(f"    det J = {det:.10f}")
    print(f"    g(q)  = {fmt_vec(grav, 5)} N m")
    if VERBOSE:
        print(f"    diag M = {fmt_vec(np.diag(mass), 5)}")
        print(f"    sigma  = {fmt_vec(np.linalg.svd(jac, compute_uv=False))}")
    if ideal:
        close("generic q: EE p", t[:3, 3], [0.021721, 0.145542, 0.524653], 1e-6)
        close("generic q: R", t[:3, :3], [[-0.350343, 0.846402, -0.401079],
                                          [0.330052, 0.512315, 0.792842],
                                          [0.876542, 0.145390, -0.458843]], 1e-6)
        close("generic q: det J == -0.0110502320", det, -0.0110502320, 1e-10)
        close("generic q: det J == -0.0225 sin0.7 sin^2 1.2 cos0.5", det,
              -0.0225 * math.sin(0.7) * math.sin(1.2) ** 2 * math.cos(0.5), 1e-15)
        close("generic q: sigma(J)", np.linalg.svd(jac, compute_uv=False),
              [1.814939, 1.530459, 0.878368, 0.308668, 0.142529, 0.102947], 1e-6)
        close("generic q: g(q) == (-4.39181, -2.72590, 2.31786, -0.29774, -0.03090, -0.10052)",
              grav, [-4.39181, -2.72590, 2.31786, -0.29774, -0.03090, -0.10052], 6e-6)
        close("generic q: diag M == (0.08300, 0.35595, 0.05142, 0.05801, 0.00095, 0.00150)",
              np.diag(mass), [0.08300, 0.35595, 0.05142, 0.05801, 0.00095, 0.00150], 6e-6)
        lam = np.linalg.inv(jac @ np.linalg.solve(mass, jac.T))
        close("generic q: Lambda_11 == 1.62346", lam[0, 0], 1.62346, 6e-6)
        # ideal-arm determinant identity at random q
        err = 0.0
        for _ in range(200):
            q = rng.uniform(-PI, PI, 6)
            _, jr, _, _ = urdf_model(u, "base", q, g0)
            err = max(err, abs(np.linalg.det(jr) + 0.3 ** 2 * 0.25 * math.sin(q[1]) * math.sin(q[3]) ** 2 * math.cos(q[4])))
        check("det J == -d3^2 d5 s2 s4^2 c5 at 200 random q", err < 1e-14, f"max err {err:.1e}")
        qh = np.array([PI / 2, PI / 2, 0, 0, 0, 0])
        th, _, _, gh = urdf_model(u, "base", qh, g0)
        close("hanging q=(90,90,0,0,0,0) deg: EE p == (0, 0.65, 0)", th[:3, 3], [0, 0.65, 0], 1e-12)
        close("hanging: g(q) == 0", gh, np.zeros(6), 1e-12)
        qb = np.array([0, PI / 2, 0, 0, 0, 0])
        _, jb, _, _ = urdf_model(u, "base", qb, g0)
        check("boundary q=(0,90,0,0,0,0) deg: rank 4", np.linalg.matrix_rank(jb, tol=1e-9) == 4)
        qs = np.array([0, 0, 0, -PI / 2, 0, 0])
        _, js, _, _ = urdf_model(u, "base", qs, g0)
        close("shoulder internal q=(0,0,0,-90,0,0) deg: row2 + 0.35 row6 == 0", js[1] + 0.35 * js[5],
              np.zeros(6), 1e-12)
    else:
        close("generic q: det J == -0.0116358630", det, -0.0116358630, 1e-10)
        qb = np.array([0, PI / 2, 0, 0, 0, 0])
        _, jb, _, _ = urdf_model(u, "base", qb, g0)
        sv = np.linalg.svd(jb, compute_uv=False)
        check("boundary q=(0,90,0,0,0,0) deg: rank 5", np.linalg.matrix_rank(jb, tol=1e-9) == 5)
        close("boundary: sigma_5 == 0.013042", sv[4], 0.013042, 1e-6)
    pinocchio_crosscheck(path, "base", 6, rng)
    return u


def check_planar(path, rng):
    print(f"\n== {os.path.relpath(path, HERE)} ==")
    u = Urdf(path)
    lint(u, "world", ["link1", "link2", "link3"])
    chain = u.chain("world", "tool")
    check("chain world->tool: joint1..joint3 + tool_joint",
          [j.get("name") for j in chain] == ["joint1", "joint2", "joint3", "tool_joint"])
    lim = limits(u, chain)
    check("limits allow theta = +-pi (math.pi inclusive)",
          all(lo <= -PI and hi >= PI for lo, hi, _, _ in lim))
    g0 = world_gravity_in_base(u, "world")
    # planar table: dyn CoM in frame i is (-0.5, 0, 0) (frame i sits at the distal end of link i)
    compare_random(u, "world", PLANAR_TABLE, PLANAR_DYN, g0, rng)
    err = 0.0
    for _ in range(200):
        q = rng.uniform(-PI, PI, 3)
        t, jac, _, grav = urdf_model(u, "world", q, g0)
        s1, s12, s123 = math.sin(q[0]), math.sin(q[0] + q[1]), math.sin(q.sum())
        c1, c12, c123 = math.cos(q[0]), math.cos(q[0] + q[1]), math.cos(q.sum())
        jt = np.array([[-s1 - s12 - s123, -s12 - s123, -s123], [c1 + c12 + c123, c12 + c123, c123], [1, 1, 1]])
        err = max(err, np.abs(jac[[0, 1, 5]] - jt).max(), abs(np.linalg.det(jac[[0, 1, 5]]) - math.sin(q[1])),
                  np.abs(t[:3, 3] - [c1 + c12 + c123, s1 + s12 + s123, 0]).max(), np.abs(grav).max())
    check("J~ (rows vx, vy, wz) == closed form, det J~ == s2, p == closed form, g == 0 (200 q)",
          err < 1e-12, f"max err {err:.1e}")
    for q, want in (((0.3, PI, 0.5), [2.909395, 0.539061, 0]), ((0.3, 0.0, 0.5), [3.974722, 0.683431, 0])):
        _, jac, _, _ = urdf_model(u, "world", np.array(q), g0)
        close(f"theta={q}: sigma(J~)", np.linalg.svd(jac[[0, 1, 5]], compute_uv=False), want, 1e-6)
    pinocchio_crosscheck(path, "world", 3, rng)
    return u


def check_puma(path, rng):
    print(f"\n== {os.path.relpath(path, HERE)} ==")
    u = Urdf(path)
    lint(u, "world", [f"link{i}" for i in range(1, 7)])
    chain = u.chain("base", "tool")
    check("chain base->tool: joint1..joint6 + tool_joint",
          [j.get("name") for j in chain] == [f"joint{i}" for i in range(1, 7)] + ["tool_joint"])
    lim = limits(u, chain)
    check("position limits == Corke qlim", np.allclose([l[:2] for l in lim],
                                                       np.array(PUMA_QLIM_DEG) * DEG, atol=1e-15, rtol=0))
    g0 = world_gravity_in_base(u, "base")
    close("gravity in frame 0 == (0, 0, -9.81)", g0, [0, 0, -9.81], 1e-15)
    compare_random(u, "base", PUMA_TABLE, PUMA_DYN, g0, rng)
    # Reference values printed in Corke, "Robotics, Vision and Control" (RTB examples), recalled:
    qn = np.array([0, PI / 4, PI, 0, PI / 4, 0])
    qs = np.array([0, 0, -PI / 2, 0, 0, 0])
    tn, _, _, gn = urdf_model(u, "base", qn, g0)
    _, _, _, gs = urdf_model(u, "base", qs, g0)
    print(f"  qn: tool p = {fmt_vec(tn[:3, 3], 4)}, gravload = {fmt_vec(gn, 4)}")
    print(f"  qs: gravload = {fmt_vec(gs, 4)}")
    close("qn: fkine translation == (0.5963, -0.1501, -0.0144) [Corke]", tn[:3, 3],
          [0.5963, -0.1501, -0.0144], 6e-5)
    close("qn: fkine rotation == [[0,0,1],[0,1,0],[-1,0,0]] [Corke]", tn[:3, :3],
          [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], 1e-12)
    close("qn: gravload == (0, 31.6399, 6.0351, 0, 0.0283, 0) [Corke]", gn,
          [0, 31.6399, 6.0351, 0, 0.0283, 0], 6e-5)
    close("qs: gravload == (0, 46.0069, 8.7722, 0, 0.0283, 0) [Corke]", gs,
          [0, 46.0069, 8.7722, 0, 0.0283, 0], 6e-5)
    # effort stand-ins must exceed the static gravity load everywhere in the joint box
    gmax = np.zeros(6)
    for _ in range(2000):
        q = np.array([rng.uniform(lo, hi) for lo, hi, _, _ in lim])
        gmax = np.maximum(gmax, np.abs(urdf_model(u, "base", q, g0)[3]))
    check("effort limits > max |g(q)| over 2000 random q in the limits",
          all(gmax < np.array([l[3] for l in lim])), f"max |g| = {fmt_vec(gmax, 2)}")
    pinocchio_crosscheck(path, "base", 6, rng)
    return u


def main():
    rng = np.random.default_rng(20240601)
    check_ntu(os.path.join(HERE, "ntu_arm", "ntu_arm_ideal.urdf"), 0.0, 0.0, True, rng)
    check_ntu(os.path.join(HERE, "ntu_arm", "ntu_arm.urdf"), 0.012, 0.010, False, rng)
    check_planar(os.path.join(HERE, "planar_3r", "planar_3r.urdf"), rng)
    check_puma(os.path.join(HERE, "puma560", "puma560.urdf"), rng)
    print()
    if FAILURES:
        print(f"{len(FAILURES)} check(s) FAILED:")
        for f in FAILURES:
            print("  -", f)
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
