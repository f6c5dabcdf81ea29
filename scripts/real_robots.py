#!/usr/bin/env python3
"""Independent check of the URDF loader's masses and inertias on real robots' URDFs.

The URDFs come from pip packages (``pybullet_data`` of ``pybullet``, and ``example-robot-data``).
The reference is computed with pinocchio (``pin.buildModelFromUrdf``, which merges the links
joined by fixed joints into the body of their parent moving joint), and cross-checked against a
second, hand-written computation from the raw XML (forward kinematics of the joint origins at
zero, URDF ``rpy`` as R = Rz(yaw) Ry(pitch) Rx(roll), parallel-axis sums per fused group).

Everything is at the zero configuration (every joint's displacement 0), the URDF root link at the
origin with identity pose. A "fused body" is a group of links joined by fixed joints, named by
the group's root link (the child link of its moving joint, or the URDF root link for the base).

Modes:

    python3 scripts/real_robots.py reference --out scripts/real_robots_reference.json
    python3 scripts/real_robots.py compare --aerotail PATH_TO_BINARY [--reference FILE]
    python3 scripts/real_robots.py table          # the README's robot table, from the URDFs

``compare`` runs ``PATH_TO_BINARY inspect URDF --json --lenient-inertia`` for each robot and compares with the
committed reference (see ``--help``). It exits 1 when a robot fails, 2 when a robot's URDF
cannot be found or the binary cannot be run or prints no JSON.
"""

from __future__ import annotations

import argparse
import collections
import importlib.metadata
import json
import math
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np

# ---------------------------------------------------------------------------------------------
# The robots
# ---------------------------------------------------------------------------------------------

#: (id, package, path inside the package's data folder, kind)
ROBOTS = [
    ("a1", "pybullet", "a1/a1.urdf", "quadruped"),
    ("laikago_toes", "pybullet", "laikago/laikago_toes.urdf", "quadruped"),
    ("mini_cheetah", "pybullet", "mini_cheetah/mini_cheetah.urdf", "quadruped"),
    ("minitaur", "pybullet", "quadruped/minitaur.urdf", "quadruped"),
    ("franka_panda", "pybullet", "franka_panda/panda.urdf", "arm"),
    ("kuka_iiwa", "pybullet", "kuka_iiwa/model.urdf", "arm"),
    ("xarm6_with_gripper", "pybullet", "xarm/xarm6_with_gripper.urdf", "arm"),
    ("racecar", "pybullet", "racecar/racecar.urdf", "wheeled"),
    ("solo12", "example-robot-data", "robots/solo_description/robots/solo12.urdf", "quadruped"),
    ("go2", "example-robot-data", "robots/go2_description/urdf/go2.urdf", "quadruped"),
    ("anymal_c", "example-robot-data", "robots/anymal_c_simple_description/urdf/anymal.urdf",
     "quadruped"),
    ("bolt", "example-robot-data", "robots/bolt_description/robots/bolt.urdf", "biped"),
    ("so101", "example-robot-data", "robots/so_arm_description/urdf/so101.urdf", "arm"),
    ("finger_edu", "example-robot-data", "robots/finger_edu_description/robots/finger_edu.urdf",
     "arm"),
    ("allegro_right_hand", "example-robot-data",
     "robots/allegro_hand_description/urdf/allegro_right_hand.urdf", "hand"),
    ("ur5", "example-robot-data", "robots/ur_description/urdf/ur5_robot.urdf", "arm"),
    ("baxter", "example-robot-data", "robots/baxter_description/urdf/baxter.urdf",
     "dual arm"),
    ("icub", "example-robot-data", "robots/icub_description/robots/icub.urdf", "humanoid"),
    ("tiago", "example-robot-data", "robots/tiago_description/robots/tiago.urdf",
     "wheeled mobile manipulator"),
    ("simple_humanoid", "example-robot-data",
     "robots/simple_humanoid_description/urdf/simple_humanoid.urdf", "humanoid (toy)"),
]

#: The pip distribution that ships each package's data.
DISTRIBUTIONS = {"pybullet": "pybullet", "example-robot-data": "example-robot-data"}

# Tolerances of `compare` (relative unless said).
MASS_REL = 1e-6
COM_ABS_M = 1e-6
COM_REL = 1e-6
INERTIA_REL = 1e-6
INERTIA_FLOOR = 1e-12  # kg m^2: the Frobenius norm below which the inertia error is absolute
# (and, in the feature notes, the largest entry below which an inertia counts as zero)
AXIS_ABS = 1e-6  # rapier's poses are f32 (eps 1.2e-7), composed along each chain

# Agreement required between pinocchio and the hand computation (relative), and the inertia
# norm below which their difference is taken as absolute (a point mass's parallel-axis term
# is m |c - com|^2 ~ 1e-34 kg m^2 of rounding in one and exactly 0 in the other).
CROSS_CHECK_REL = 1e-9
CROSS_CHECK_FLOOR = 1e-15


def data_root(package: str) -> str:
    """The folder that ROBOTS' paths are relative to, for an installed package."""
    if package == "pybullet":
        import pybullet_data

        return pybullet_data.getDataPath()
    if package == "example-robot-data":
        dist = importlib.metadata.distribution("example-robot-data")
        return str(dist.locate_file("cmeel.prefix/share/example-robot-data"))
    raise ValueError(package)


def package_version(package: str) -> str:
    return importlib.metadata.version(DISTRIBUTIONS[package])


def urdf_path(package: str, rel: str) -> str:
    return os.path.join(data_root(package), rel)


# ---------------------------------------------------------------------------------------------
# URDF XML: poses and the hand computation
# ---------------------------------------------------------------------------------------------

MOVING = ("revolute", "continuous", "prismatic", "floating", "planar")


def floats(s: str | None, default):
    if s is None:
        return list(default)
    v = [float(x) for x in s.split()]
    if len(v) != len(default):
        raise ValueError(f"expected {len(default)} numbers, got {s!r}")
    return v


def rot_rpy(r: float, p: float, y: float) -> np.ndarray:
    """URDF convention: R = Rz(yaw) @ Ry(pitch) @ Rx(roll), fixed axes."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), \
        math.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def origin_of(el) -> tuple[np.ndarray, np.ndarray]:
    """(R, p) of an element's <origin> child (identity when absent)."""
    o = el.find("origin") if el is not None else None
    if o is None:
        return np.eye(3), np.zeros(3)
    xyz = floats(o.get("xyz"), [0, 0, 0])
    rpy = floats(o.get("rpy"), [0, 0, 0])
    return rot_rpy(*rpy), np.array(xyz, dtype=float)


class Urdf:
    """The parts of a URDF that the mass check needs, read straight from the XML."""

    def __init__(self, path: str):
        self.path = path
        with open(path, "rb") as f:
            self.raw = f.read()
        self.root = ET.fromstring(self.raw)
        self.name = self.root.get("name")
        self.links = {l.get("name"): l for l in self.root.findall("link")}
        self.joints = [j for j in self.root.findall("joint")]
        self.parent_joint = {j.find("child").get("link"): j for j in self.joints}
        roots = [n for n in self.links if n not in self.parent_joint]
        if len(roots) != 1:
            raise ValueError(f"{path}: {len(roots)} root links")
        self.root_link = roots[0]
        self.children = collections.defaultdict(list)
        for j in self.joints:
            self.children[j.find("parent").get("link")].append(j)

    # -- kinematics at zero ------------------------------------------------------------------

    def link_poses(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """World (R, p) of every link frame, all joints at zero, root at the origin."""
        poses = {self.root_link: (np.eye(3), np.zeros(3))}
        stack = [self.root_link]
        while stack:
            parent = stack.pop()
            rp, pp = poses[parent]
            for j in self.children[parent]:
                rj, pj = origin_of(j)
                child = j.find("child").get("link")
                poses[child] = (rp @ rj, pp + rp @ pj)
                stack.append(child)
        return poses

    def groups(self) -> dict[str, list[str]]:
        """Fused groups: group root link -> links (root first, then depth-first order)."""
        out = {}
        heads = [self.root_link] + [j.find("child").get("link") for j in self.joints
                                    if j.get("type") in MOVING]
        for head in heads:
            members, stack = [], [head]
            while stack:
                l = stack.pop(0)
                members.append(l)
                stack[0:0] = [j.find("child").get("link") for j in self.children[l]
                              if j.get("type") == "fixed"]
            out[head] = members
        return out

    def inertial(self, link: str):
        """(mass, R, p, I3) of a link's first <inertial> in the link frame, or None."""
        i = self.links[link].find("inertial")
        if i is None:
            return None
        m = float(i.find("mass").get("value"))
        r, p = origin_of(i)
        t = i.find("inertia")
        g = {k: float(t.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        I = np.array([[g["ixx"], g["ixy"], g["ixz"]],
                      [g["ixy"], g["iyy"], g["iyz"]],
                      [g["ixz"], g["iyz"], g["izz"]]])
        return m, r, p, I

    def hand_bodies(self) -> dict[str, dict]:
        """The fused bodies by the hand computation (parallel-axis sums in world axes)."""
        poses = self.link_poses()
        out = {}
        for head, members in self.groups().items():
            parts = []
            for l in members:
                ine = self.inertial(l)
                if ine is None:
                    continue
                m, r, p, I = ine
                rl, pl = poses[l]
                parts.append((m, pl + rl @ p, (rl @ r) @ I @ (rl @ r).T))
            mass = sum(m for m, _, _ in parts)
            if mass > 0:
                com = sum(m * c for m, c, _ in parts) / mass
            else:
                com = poses[head][1].copy()  # undefined: the group root's frame origin
            inertia = np.zeros((3, 3))
            for m, c, I in parts:
                d = c - com
                inertia += I + m * (d @ d * np.eye(3) - np.outer(d, d))
            out[head] = {"links": members, "mass_kg": mass, "com_world_m": com,
                         "inertia_world_kg_m2": inertia}
        return out

    def hand_joints(self) -> list[dict]:
        poses = self.link_poses()
        out = []
        for j in self.joints:
            child = j.find("child").get("link")
            a = j.find("axis")
            axis = np.array(floats(a.get("xyz") if a is not None else None, [1, 0, 0]))
            n = np.linalg.norm(axis)
            axis_world = poses[child][0] @ (axis / n if n > 0 else axis)
            out.append({"name": j.get("name"), "type": j.get("type"),
                        "parent": j.find("parent").get("link"), "child": child,
                        "axis_world": axis_world})
        return out


# ---------------------------------------------------------------------------------------------
# pinocchio
# ---------------------------------------------------------------------------------------------

ROOT_JOINT = "__aerotail_reference_root__"


def pinocchio_bodies(u: Urdf) -> tuple[dict[str, dict], dict[str, np.ndarray]]:
    """Fused bodies and moving joints' world axes from pinocchio at the neutral configuration."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(u.path, pin.JointModelFreeFlyer(), ROOT_JOINT)
    data = model.createData()
    q = pin.neutral(model)  # identity free flyer, every joint at 0 (continuous: cos 1, sin 0)
    pin.forwardKinematics(model, data, q)
    by_joint_name = {j.get("name"): j for j in u.joints}
    bodies, axes = {}, {}
    for jid in range(1, model.njoints):
        jname = model.names[jid]
        if jname == ROOT_JOINT:
            head = u.root_link
        else:
            head = by_joint_name[jname].find("child").get("link")
        links = [f.name for f in model.frames
                 if f.type == pin.FrameType.BODY and f.parentJoint == jid]
        Y = model.inertias[jid]
        M = data.oMi[jid]
        R = M.rotation
        bodies[head] = {
            "links": links,
            "mass_kg": float(Y.mass),
            "com_world_m": np.array(M.act(Y.lever)),
            "inertia_world_kg_m2": R @ np.array(Y.inertia) @ R.T,
        }
        if jname != ROOT_JOINT:
            # The motion subspace (pinocchio: linear then angular, joint frame) in world axes.
            S = np.array(data.joints[jid].S, dtype=float).reshape(6, -1)
            if S.shape[1] == 1:
                t = by_joint_name[jname].get("type")
                axes[jname] = R @ (S[:3, 0] if t == "prismatic" else S[3:, 0])
    return bodies, axes


# ---------------------------------------------------------------------------------------------
# Features and odd inertias
# ---------------------------------------------------------------------------------------------

LINK_KNOWN = {"inertial", "visual", "collision"}
JOINT_KNOWN = {"origin", "parent", "child", "axis", "limit", "dynamics", "calibration", "mimic",
               "safety_controller"}
ROBOT_KNOWN = {"link", "joint", "material", "transmission", "gazebo", "sensor"}
GEOMETRY_KNOWN = {"box", "cylinder", "sphere", "mesh"}


def resolve_mesh(urdf_file: str, filename: str) -> str | None:
    """Where a mesh is on disk: relative to the URDF's folder; ``package://PKG/rest`` as
    ``A/PKG/rest`` for the nearest folder A up from the URDF's folder (ROS convention: a
    package's folder bears its name; pybullet's ``package://meshes/x`` then resolves too)."""
    base = os.path.dirname(os.path.abspath(urdf_file))
    if filename.startswith("file://"):
        p = filename[len("file://"):]
        return p if os.path.exists(p) else None
    if filename.startswith("package://"):
        rest = filename[len("package://"):]
        a = base
        while True:
            c = os.path.join(a, rest)
            if os.path.exists(c):
                return c
            up = os.path.dirname(a)
            if up == a:
                return None
            a = up
    p = filename if os.path.isabs(filename) else os.path.join(base, filename)
    return p if os.path.exists(p) else None


def principal(I: np.ndarray) -> np.ndarray:
    return np.linalg.eigvalsh((I + I.T) / 2)


def inertia_oddities(what: str, mass: float, I: np.ndarray) -> list[str]:
    """Problems of a (link or fused) inertia about its centre of mass. Tolerance: 1e-9 of the
    largest entry; an inertia whose largest entry is below 1e-12 kg m^2 is called zero."""
    out = []
    scale = float(abs(I).max())
    tol = 1e-9 * scale
    d = np.diag(I)
    if scale == 0.0:
        if mass > 0:
            out.append(f"{what}: mass {mass:g} kg with all-zero inertia (point mass)")
        return out
    if mass == 0:
        out.append(f"{what}: mass 0 with non-zero inertia (diag {d.tolist()})")
    if scale < INERTIA_FLOOR:
        out.append(f"{what}: mass {mass:g} kg with an inertia of rounding size (largest entry "
                   f"{scale:.3g} kg m^2; principal {principal(I).tolist()})")
        return out
    if (d < -tol).any():
        out.append(f"{what}: negative diagonal moment {d.tolist()}")
    e = principal(I)
    if e[0] < -tol:
        out.append(f"{what}: not positive semi-definite (principal moments {e.tolist()})")
    elif e[0] <= tol:
        out.append(f"{what}: singular, a zero principal moment (principal {e.tolist()})")
    elif e[0] + e[1] < e[2] - tol:
        out.append(f"{what}: breaks the triangle inequality: I1+I2 = {e[0] + e[1]:.6g} < "
                   f"I3 = {e[2]:.6g} (principal)")
    return out


def is_number_list(s: str, n: int) -> bool:
    toks = s.split()
    if len(toks) != n:
        return False
    try:
        return all(math.isfinite(float(t)) for t in toks)
    except ValueError:
        return False


def strict_hazards(u: Urdf) -> list[str]:
    """What in a file a strict URDF reader may refuse although urdfdom (pinocchio) takes it.
    urdf-rs 0.9's known limits are included: it sorts a link's <visual>/<inertial> into one
    list before <collision>, so a <visual> after an <inertial> after a <visual> (or two
    <inertial>) gives serde a duplicate field; it requires <limit velocity>, a name on every
    <material>, exactly one known shape in <geometry>, and 3 numbers in xyz/rpy/scale."""
    out = []
    r = u.root
    for name, l in u.links.items():
        vi = [c.tag for c in l if c.tag in ("visual", "inertial")]
        runs = [t for k, t in enumerate(vi) if k == 0 or vi[k - 1] != t]
        if runs.count("visual") > 1 or vi.count("inertial") > 1:
            out.append(f"link {name}: <visual>/<inertial> order {','.join(vi)}")
        for v in l:
            if v.tag not in ("visual", "collision"):
                continue
            for m in v.findall("material"):
                if m.get("name") is None:
                    out.append(f"link {name}: <{v.tag}><material> without a name")
            g = v.find("geometry")
            shapes = [c.tag for c in g] if g is not None else []
            if len(shapes) != 1 or shapes[0] not in GEOMETRY_KNOWN | {"capsule"}:
                out.append(f"link {name}: <{v.tag}><geometry> holds {shapes}")
    for e in r.iter():
        for a, n in (("xyz", 3), ("rpy", 3), ("size", 3), ("scale", 3), ("rgba", 4)):
            v = e.get(a)
            if v is not None and not is_number_list(v, n):
                out.append(f"<{e.tag} {a}={v!r}>: not {n} numbers")
    for j in u.joints:
        lim = j.find("limit")
        if lim is not None and lim.get("velocity") is None:
            out.append(f"joint {j.get('name')}: <limit> without velocity")
        sc = j.find("safety_controller")
        if sc is not None and sc.get("k_velocity") is None:
            out.append(f"joint {j.get('name')}: <safety_controller> without k_velocity")
        if j.get("type") in ("revolute", "prismatic") and lim is None:
            out.append(f"joint {j.get('name')}: {j.get('type')} without <limit>")
    for i in r.iter("inertia"):
        missing = [k for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz") if i.get(k) is None]
        if missing:
            out.append(f"<inertia> without {missing}")
    if b"\0" in u.raw:
        out.append("NUL byte in the file")
    return out


def features(u: Urdf) -> dict:
    r = u.root
    f: dict = {}
    meshes = [m.get("filename", "") for m in r.iter("mesh")]
    f["mesh_formats"] = sorted({os.path.splitext(m)[1] for m in meshes})
    styles = collections.Counter()
    for m in meshes:
        if m.startswith("package://"):
            pkg = m[len("package://"):].split("/")[0]
            styles[f"package://{pkg}/"] += 1
        elif "://" in m:
            styles[m.split("://")[0] + "://"] += 1
        elif os.path.isabs(m):
            styles["absolute"] += 1
        else:
            styles["relative"] += 1
    f["mesh_paths"] = dict(styles)
    f["meshes"] = len(meshes)
    f["meshes_missing"] = sorted({m for m in meshes if resolve_mesh(u.path, m) is None})
    f["mesh_scale_attr"] = sum(1 for m in r.iter("mesh") if m.get("scale"))
    geoms = collections.Counter()
    for g in r.iter("geometry"):
        for c in g:
            geoms[c.tag] += 1
    f["geometry"] = dict(geoms)
    f["capsule_elements"] = sum(1 for _ in r.iter("capsule"))
    f["capsule_geometries"] = sum(1 for g in r.iter("geometry") for c in g if c.tag == "capsule")
    f["links"] = len(u.links)
    f["joint_types"] = dict(collections.Counter(j.get("type") for j in u.joints))
    f["fixed_joints"] = f["joint_types"].get("fixed", 0)
    interleaved, unknown_link, multi_inertial, no_inertial, massless = [], set(), [], [], []
    inertial_rpy, offdiag, named_vis = [], [], 0
    for name, l in u.links.items():
        tags = [c.tag for c in l if isinstance(c.tag, str)]
        runs = [t for k, t in enumerate(tags) if k == 0 or tags[k - 1] != t]
        if len(runs) != len(set(runs)):
            interleaved.append(f"{name}: {','.join(runs)}")
        unknown_link |= {t for t in tags if t not in LINK_KNOWN}
        if len(l.findall("inertial")) > 1:
            multi_inertial.append(name)
        ine = u.inertial(name)
        if ine is None:
            no_inertial.append(name)
            continue
        m, rot, _, I = ine
        if m == 0:
            massless.append(name)
        i = l.find("inertial")
        o = i.find("origin")
        if o is not None and any(floats(o.get("rpy"), [0, 0, 0])):
            inertial_rpy.append(name)
        if I[0, 1] or I[0, 2] or I[1, 2]:
            offdiag.append(name)
        named_vis += sum(1 for v in l if v.tag in ("visual", "collision") and v.get("name"))
    f["interleaved_links"] = interleaved
    f["unknown_link_elements"] = sorted(unknown_link)
    f["multiple_inertials"] = multi_inertial
    f["links_without_inertial"] = len(no_inertial)
    f["links_with_mass_0"] = massless
    f["inertial_origin_rpy_nonzero"] = inertial_rpy
    f["non_diagonal_inertias"] = len(offdiag)
    f["named_visual_or_collision"] = named_vis
    unknown_joint, limits, no_vel, no_eff, dyn, mimic, lim_bad = set(), 0, [], [], 0, [], []
    for j in u.joints:
        unknown_joint |= {c.tag for c in j if isinstance(c.tag, str) and c.tag not in JOINT_KNOWN}
        lim = j.find("limit")
        if lim is not None:
            limits += 1
            if lim.get("velocity") is None:
                no_vel.append(j.get("name"))
            if lim.get("effort") is None:
                no_eff.append(j.get("name"))
            lo, hi = lim.get("lower"), lim.get("upper")
            if lo is not None and hi is not None and float(lo) > float(hi):
                lim_bad.append(j.get("name"))
        if j.find("dynamics") is not None:
            dyn += 1
        if j.find("mimic") is not None:
            mimic.append(j.get("name"))
    f["unknown_joint_elements"] = sorted(unknown_joint)
    f["joints_with_limit"] = limits
    f["revolute_or_prismatic_without_limit"] = [
        j.get("name") for j in u.joints
        if j.get("type") in ("revolute", "prismatic") and j.find("limit") is None]
    f["limit_without_velocity"] = no_vel
    f["limit_without_effort"] = no_eff
    f["limit_lower_above_upper"] = lim_bad
    f["joints_with_dynamics"] = dyn
    f["mimic_joints"] = mimic
    f["unknown_robot_elements"] = sorted({c.tag for c in r if isinstance(c.tag, str)}
                                         - ROBOT_KNOWN)
    f["ros_extension_elements"] = sorted({c.tag for c in r if c.tag in ("transmission",
                                                                         "gazebo")})
    # <sensor> is in the URDF spec's list but urdfdom's model parser skips it.
    f["spec_elements_rarely_read"] = sorted({c.tag for c in r if c.tag == "sensor"})
    f["xml_declaration"] = u.raw.lstrip().startswith(b"<?xml")
    f["crlf"] = b"\r\n" in u.raw
    f["namespaces"] = sorted({a.split("=")[0] for a in u.raw.decode("utf-8", "replace").split()
                              if a.startswith("xmlns")})
    f["strict_loader_hazards"] = strict_hazards(u)
    return f


def oddities(u: Urdf, bodies: dict[str, dict]) -> dict:
    link_odd = []
    for name in u.links:
        ine = u.inertial(name)
        if ine is not None:
            link_odd += inertia_oddities(f"link {name}", ine[0], ine[3])
    body_odd = []
    for head, b in bodies.items():
        body_odd += inertia_oddities(f"body {head}", b["mass_kg"], b["inertia_world_kg_m2"])
    # Moving joints whose child group has no mass (a loader that requires mass refuses them),
    # and those whose child link itself is massless but a fixed link makes the group massive.
    groups = u.groups()
    child_group_massless, child_link_massless = [], []
    for j in u.joints:
        if j.get("type") not in MOVING:
            continue
        child = j.find("child").get("link")
        ine = u.inertial(child)
        if bodies[child]["mass_kg"] == 0:
            child_group_massless.append(f"{j.get('name')} -> {child}")
        elif ine is None or ine[0] == 0:
            child_link_massless.append(f"{j.get('name')} -> {child} "
                                       f"(mass from {', '.join(groups[child][1:])})")
    return {
        "link_inertias": link_odd,
        "fused_body_inertias": body_odd,
        "root_group_massless": bodies[u.root_link]["mass_kg"] == 0,
        "moving_joint_child_group_massless": child_group_massless,
        "moving_joint_child_link_massless_group_massive": child_link_massless,
    }


def scale_of(u: Urdf) -> dict:
    masses, moments = [], []
    for name in u.links:
        ine = u.inertial(name)
        if ine is None or ine[0] <= 0:
            continue
        masses.append(ine[0])
        big = float(abs(ine[3]).max())
        if big >= INERTIA_FLOOR:  # leave out zero and rounding-size inertias, singular axes
            moments += [x for x in principal(ine[3]) if x > 1e-9 * big]
    total = sum(masses)
    mn = min(masses) if masses else 0.0
    mi = min(moments) if moments else 0.0
    label = "gram-scale links" if (mn < 0.05 or (0 < mi < 1e-5)) else "kg-scale"
    return {"total_mass_kg": total, "min_link_mass_kg": mn,
            "min_principal_moment_kg_m2": mi, "label": label,
            "note": "over links with mass > 0; the moment leaves out zero, rounding-size "
                    "(< 1e-12 kg m^2) and singular principal moments"}


# ---------------------------------------------------------------------------------------------
# reference
# ---------------------------------------------------------------------------------------------

def rel_err(a: np.ndarray, b: np.ndarray, floor: float) -> float:
    return float(np.linalg.norm(np.asarray(a) - np.asarray(b)) / max(np.linalg.norm(b), floor))


def cross_check(u: Urdf, pin_b: dict, hand_b: dict, pin_axes: dict) -> dict:
    """Worst disagreements between pinocchio and the hand computation; raises on a real one."""
    problems = []
    if set(pin_b) != set(hand_b):
        problems.append(f"body sets differ: pinocchio-only {sorted(set(pin_b) - set(hand_b))}, "
                        f"hand-only {sorted(set(hand_b) - set(pin_b))}")
    worst = {"mass": 0.0, "com": 0.0, "inertia": 0.0, "axis": 0.0}
    for head in set(pin_b) & set(hand_b):
        p, h = pin_b[head], hand_b[head]
        if sorted(p["links"]) != sorted(h["links"]):
            problems.append(f"{head}: links pinocchio {p['links']} vs hand {h['links']}")
        dm = abs(p["mass_kg"] - h["mass_kg"])
        worst["mass"] = max(worst["mass"], dm / h["mass_kg"] if h["mass_kg"] > 0 else dm)
        if h["mass_kg"] > 0:
            worst["com"] = max(worst["com"], float(np.linalg.norm(p["com_world_m"]
                                                                  - h["com_world_m"]))
                               / max(1.0, float(np.linalg.norm(h["com_world_m"]))))
        worst["inertia"] = max(worst["inertia"], rel_err(p["inertia_world_kg_m2"],
                                                         h["inertia_world_kg_m2"],
                                                         CROSS_CHECK_FLOOR))
    for j in u.hand_joints():
        if j["name"] in pin_axes:
            worst["axis"] = max(worst["axis"], float(np.linalg.norm(pin_axes[j["name"]]
                                                                    - j["axis_world"])))
    for k, v in worst.items():
        if v > CROSS_CHECK_REL:
            problems.append(f"worst {k} disagreement {v:.3g} > {CROSS_CHECK_REL:g}")
    return {"worst": worst, "problems": problems}


def reference_of(rid: str, package: str, rel: str, kind: str) -> dict:
    path = urdf_path(package, rel)
    u = Urdf(path)
    pin_b, pin_axes = pinocchio_bodies(u)
    hand_b = u.hand_bodies()
    check = cross_check(u, pin_b, hand_b, pin_axes)
    bodies = []
    for head in sorted(pin_b):
        b = pin_b[head]
        bodies.append({
            "name": head,
            "links": sorted(b["links"]),
            "mass_kg": b["mass_kg"],
            # A massless body's centre of mass is undefined: the hand computation's choice
            # (the group root's frame origin) is written, and compare does not check it.
            "com_world_m": (b["com_world_m"] if b["mass_kg"] > 0
                            else hand_b[head]["com_world_m"]).tolist(),
            "inertia_world_kg_m2": b["inertia_world_kg_m2"].tolist(),
        })
    joints = []
    for j in u.hand_joints():
        axis = pin_axes.get(j["name"], j["axis_world"])
        joints.append({"name": j["name"], "type": j["type"], "parent": j["parent"],
                       "child": j["child"], "axis_world": np.asarray(axis).tolist()})
    return {
        "id": rid,
        "package": package,
        "package_version": package_version(package),
        "path": rel,
        "kind": kind,
        "robot": u.name,
        "root_link": u.root_link,
        "total_mass_kg": float(sum(b["mass_kg"] for b in bodies)),
        "scale": scale_of(u),
        "bodies": bodies,
        "joints": joints,
        "features": features(u),
        "oddities": oddities(u, pin_b),
        "pinocchio_vs_hand": check,
    }


def compact_json(obj) -> str:
    """Indented JSON with each list of numbers or strings (and each 3x3 matrix) on one line."""
    import re

    text = json.dumps(obj, indent=1)
    scalar_list = re.compile(r"\[\s*((?:[-+0-9.eE]+|\"[^\"\n]*\"|true|false|null)"
                             r"(?:,\s*(?:[-+0-9.eE]+|\"[^\"\n]*\"|true|false|null))*)\s*\]")
    text = scalar_list.sub(lambda m: "[" + ", ".join(x.strip() for x in
                                                      re.split(r",\s*\n\s*", m.group(1)))
                           + "]", text)
    matrix = re.compile(r"\[\s*(\[[^\[\]\n]*\](?:,\s*\[[^\[\]\n]*\])*)\s*\]")
    return matrix.sub(lambda m: "[" + re.sub(r",\s*\n\s*", ", ", m.group(1)) + "]", text)


def cmd_reference(args) -> int:
    import pinocchio as pin

    out = {
        "generator": "scripts/real_robots.py reference",
        "conventions": "zero configuration (every joint at 0), URDF root link at the origin "
                       "with identity pose; bodies are the groups of links joined by fixed "
                       "joints, named by the group's root link; com_world_m in m, "
                       "inertia_world_kg_m2 about the body's centre of mass in world axes; "
                       "a massless body's com_world_m is its root link's origin (undefined, "
                       "not compared); joints' axis_world is the unit axis in world axes "
                       "(the joint's own <axis>, default 1 0 0, for fixed joints too)",
        "tolerances": {"mass_rel": MASS_REL, "com_abs_m": COM_ABS_M, "com_rel": COM_REL,
                       "inertia_rel_frobenius": INERTIA_REL,
                       "inertia_floor_kg_m2": INERTIA_FLOOR, "axis_abs": AXIS_ABS},
        "versions": {"pin": pin.__version__, "pybullet": package_version("pybullet"),
                     "example-robot-data": package_version("example-robot-data"),
                     "numpy": np.__version__, "python": sys.version.split()[0]},
        "robots": [],
    }
    bad = 0
    for rid, package, rel, kind in ROBOTS:
        ref = reference_of(rid, package, rel, kind)
        out["robots"].append(ref)
        w = ref["pinocchio_vs_hand"]["worst"]
        status = "agree" if not ref["pinocchio_vs_hand"]["problems"] else "DISAGREE"
        bad += status != "agree"
        print(f"{rid:20s} bodies={len(ref['bodies']):3d} mass={ref['total_mass_kg']:10.5f} kg  "
              f"pinocchio vs hand: mass {w['mass']:.1e} com {w['com']:.1e} "
              f"inertia {w['inertia']:.1e} axis {w['axis']:.1e}  {status}")
        for p in ref["pinocchio_vs_hand"]["problems"]:
            print(f"    {p}")
    text = compact_json(out)
    if args.out == "-":
        print(text)
    else:
        with open(args.out, "w") as f:
            f.write(text + "\n")
        print(f"wrote {args.out} ({len(out['robots'])} robots)")
    return 1 if bad else 0


# ---------------------------------------------------------------------------------------------
# compare
# ---------------------------------------------------------------------------------------------

def compare_robot(ref: dict, got: dict, check_joints: bool) -> tuple[dict, list[str]]:
    """Worst relative errors and the list of failures of one robot."""
    fails = []
    worst = {"mass": 0.0, "com": 0.0, "inertia": 0.0}

    def num(x):
        return np.asarray(x, dtype=float)

    tm_ref, tm = ref["total_mass_kg"], got.get("total_mass_kg")
    if tm is None:
        fails.append("no total_mass_kg")
    else:
        e = abs(tm - tm_ref) / max(tm_ref, 1e-300)
        worst["mass"] = max(worst["mass"], e)
        if e > MASS_REL:
            fails.append(f"total_mass_kg {tm!r} vs {tm_ref!r} (rel {e:.2e})")
    got_bodies = {}
    for b in got.get("bodies", []):
        if b.get("name") in got_bodies:
            fails.append(f"body {b.get('name')!r} listed twice")
        got_bodies[b.get("name")] = b
    for rb in ref["bodies"]:
        name = rb["name"]
        b = got_bodies.pop(name, None)
        if b is None:
            if rb["mass_kg"] != 0:
                fails.append(f"body {name} ({rb['mass_kg']:g} kg) missing")
            continue
        if sorted(b.get("links", [])) != rb["links"]:
            fails.append(f"body {name}: links {sorted(b.get('links', []))} vs {rb['links']}")
        m_ref, m = rb["mass_kg"], b.get("mass_kg", float("nan"))
        e = abs(m - m_ref) / m_ref if m_ref > 0 else abs(m)
        if not math.isfinite(e):
            e = math.inf
        worst["mass"] = max(worst["mass"], e)
        if not e <= (MASS_REL if m_ref > 0 else 1e-12):
            fails.append(f"body {name}: mass {m!r} vs {m_ref!r} (rel {e:.2e})")
        if m_ref > 0:
            c_ref, c = num(rb["com_world_m"]), num(b.get("com_world_m", [math.nan] * 3))
            d = float(np.linalg.norm(c - c_ref))
            tol = COM_ABS_M + COM_REL * float(np.linalg.norm(c_ref))
            # Reported as |d| / (1 m + |com|): below 1e-6 exactly when within the tolerance.
            worst["com"] = max(worst["com"], d / (1.0 + float(np.linalg.norm(c_ref)))
                               if math.isfinite(d) else math.inf)
            if not d <= tol:
                fails.append(f"body {name}: com {c.tolist()} vs {c_ref.tolist()} "
                             f"(|d| {d:.2e} m > {tol:.2e} m)")
        I_ref = num(rb["inertia_world_kg_m2"])
        I = num(b.get("inertia_world_kg_m2", [[math.nan] * 3] * 3))
        if I.shape != (3, 3):
            fails.append(f"body {name}: inertia is not 3x3")
            continue
        e = float(np.linalg.norm(I - I_ref) / max(np.linalg.norm(I_ref), INERTIA_FLOOR))
        if not math.isfinite(e):
            e = math.inf
        worst["inertia"] = max(worst["inertia"], e)
        if not e <= INERTIA_REL:
            fails.append(f"body {name}: inertia rel error {e:.2e} (ref Frobenius "
                         f"{np.linalg.norm(I_ref):.3e} kg m^2)")
    for name, b in got_bodies.items():
        fails.append(f"body {name!r} ({b.get('mass_kg')} kg) not in the reference")
    if check_joints:
        got_joints = {j.get("name"): j for j in got.get("joints", [])}
        for rj in ref["joints"]:
            if rj["type"] == "fixed":
                continue
            j = got_joints.get(rj["name"])
            if j is None:
                fails.append(f"joint {rj['name']} ({rj['type']}) missing")
                continue
            for k in ("type", "parent", "child"):
                v = str(j.get(k, ""))
                if (v.lower() if k == "type" else v) != rj[k]:
                    fails.append(f"joint {rj['name']}: {k} {j.get(k)!r} vs {rj[k]!r}")
            a = num(j.get("axis_world", [math.nan] * 3))
            d = float(np.linalg.norm(a - num(rj["axis_world"])))
            if not d <= AXIS_ABS:
                fails.append(f"joint {rj['name']}: axis_world {a.tolist()} vs "
                             f"{rj['axis_world']} (|d| {d:.2e})")
    return worst, fails


def run_inspect(binary: str, path: str) -> tuple[dict | None, str]:
    try:
        p = subprocess.run([binary, "inspect", path, "--json", "--lenient-inertia"],
                           capture_output=True, text=True, timeout=300)
    except (OSError, subprocess.TimeoutExpired) as e:
        return None, f"cannot run {binary}: {e}"
    if p.returncode != 0:
        return None, f"exit {p.returncode}: {(p.stderr or p.stdout).strip()[:500]}"
    try:
        return json.loads(p.stdout), ""
    except json.JSONDecodeError as e:
        return None, f"stdout is not JSON ({e}): {p.stdout[:200]!r}"


def cmd_compare(args) -> int:
    with open(args.reference) as f:
        reference = json.load(f)
    only = set(args.robot or [])
    rows, details, status = [], [], 0
    for ref in reference["robots"]:
        if only and ref["id"] not in only:
            continue
        try:
            path = urdf_path(ref["package"], ref["path"])
        except (ImportError, importlib.metadata.PackageNotFoundError) as e:
            rows.append((ref["id"], "-", "-", "-", "-", "-", "ERROR"))
            details.append(f"{ref['id']}: package {ref['package']} not installed ({e})")
            status = max(status, 2)
            continue
        if not os.path.exists(path):
            rows.append((ref["id"], "-", "-", "-", "-", "-", "ERROR"))
            details.append(f"{ref['id']}: {path} does not exist")
            status = max(status, 2)
            continue
        have = package_version(ref["package"])
        if have != ref["package_version"]:
            details.append(f"{ref['id']}: note: {ref['package']} {have} installed, reference "
                           f"made with {ref['package_version']}")
        got, err = run_inspect(args.aerotail, path)
        if got is None:
            rows.append((ref["id"], "-", "-", "-", "-", "-", "ERROR"))
            details.append(f"{ref['id']}: {err}")
            status = max(status, 2)
            continue
        worst, fails = compare_robot(ref, got, not args.no_joints)
        ok = not fails
        rows.append((ref["id"], str(len(got.get("bodies", []))) + f"/{len(ref['bodies'])}",
                     f"{ref['total_mass_kg']:.6g}", f"{worst['mass']:.1e}",
                     f"{worst['com']:.1e}", f"{worst['inertia']:.1e}",
                     "pass" if ok else "FAIL"))
        if not ok:
            status = max(status, 1)
            details += [f"{ref['id']}: {x}" for x in fails[:args.max_details]]
            if len(fails) > args.max_details:
                details.append(f"{ref['id']}: ... {len(fails) - args.max_details} more")
    head = ("robot", "bodies", "mass kg", "mass err", "com err", "inertia err", "result")
    widths = [max(len(str(r[k])) for r in rows + [head]) for k in range(len(head))]
    for r in [head] + rows:
        print("  ".join(str(x).ljust(w) for x, w in zip(r, widths)))
    print("(bodies: printed/reference; worst errors: mass relative; com |d| / (1 m + |com|); "
          f"inertia |dI|_F / max(|I|_F, {INERTIA_FLOOR:g}); each must be <= 1e-6)")
    for d in details:
        print(d)
    npass = sum(1 for r in rows if r[-1] == "pass")
    print(f"{npass} passed, {len(rows) - npass} failed")
    return status


# ---------------------------------------------------------------------------------------------
# table (for the README)
# ---------------------------------------------------------------------------------------------

def plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def short_features(f: dict, o: dict) -> str:
    parts = []
    if f["interleaved_links"]:
        parts.append(f"interleaved ({plural(len(f['interleaved_links']), 'link')})")
    if f["inertial_origin_rpy_nonzero"]:
        parts.append(f"inertial rpy ({len(f['inertial_origin_rpy_nonzero'])})")
    if f["non_diagonal_inertias"]:
        parts.append(f"off-diagonal ({f['non_diagonal_inertias']})")
    if f["capsule_geometries"]:
        parts.append(f"capsule geometry ({f['capsule_geometries']})")
    elif f["capsule_elements"]:
        parts.append("`<capsule>` (not a geometry: inside `<collision_checking>`)")
    unk = f["unknown_link_elements"] + f["unknown_joint_elements"] + f["unknown_robot_elements"]
    if unk:
        parts.append("unknown " + ", ".join(f"`<{x}>`" for x in unk))
    ext = f["ros_extension_elements"] + f["spec_elements_rarely_read"]
    if ext:
        parts.append(", ".join(f"`<{x}>`" for x in ext))
    if f["mimic_joints"]:
        parts.append("mimic")
    if f["limit_without_velocity"] or f["limit_without_effort"]:
        parts.append("limit w/o velocity/effort")
    if f["links_with_mass_0"] or f["links_without_inertial"]:
        parts.append(f"massless links ({len(f['links_with_mass_0']) + f['links_without_inertial']})")
    if o["root_group_massless"]:
        parts.append("**massless root**")
    if o["moving_joint_child_group_massless"]:
        parts.append(f"**massless moving body ({len(o['moving_joint_child_group_massless'])})**")
    kinds = collections.Counter()
    for x in o["link_inertias"]:
        for k in ("point mass", "rounding size", "not positive semi-definite", "singular",
                  "triangle", "mass 0 with non-zero"):
            if k in x:
                kinds[k] += 1
    names = {"point mass": "zero inertia", "rounding size": "~1e-20 inertia",
             "not positive semi-definite": "indefinite inertia", "singular": "singular inertia",
             "triangle": "triangle inequality broken", "mass 0 with non-zero": "mass 0, inertia > 0"}
    for k, n in kinds.items():
        parts.append(f"**{names[k]} ({plural(n, 'link')})**")
    if f["strict_loader_hazards"]:
        parts.append("strict-reader hazards: "
                     + "; ".join(f"`{x}`" for x in f["strict_loader_hazards"]))
    return "; ".join(parts)


def cmd_table(args) -> int:
    print("| id | package: path | kind | links / moving / fixed | meshes (paths) | scale | "
          "features |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for rid, package, rel, kind in ROBOTS:
        u = Urdf(urdf_path(package, rel))
        f = features(u)
        hb = u.hand_bodies()
        o = oddities(u, hb)
        s = scale_of(u)
        moving = sum(n for t, n in f["joint_types"].items() if t != "fixed")
        jt = ", ".join(f"{n} {t}" for t, n in sorted(f["joint_types"].items()) if t != "fixed")
        paths = ", ".join(f"`{k}`" for k in f["mesh_paths"]) or "none"
        fmts = "/".join(x.lstrip(".") for x in f["mesh_formats"]) or "primitives"
        miss = f" **{len(f['meshes_missing'])} missing**" if f["meshes_missing"] else ""
        print(f"| {rid} | {package}: `{rel}` | {kind} | {f['links']} / {moving} ({jt}) / "
              f"{f['fixed_joints']} | {fmts} ({paths}){miss} | {s['total_mass_kg']:.4g} kg, "
              f"min link {s['min_link_mass_kg']:.3g} kg, min moment "
              f"{s['min_principal_moment_kg_m2']:.2g} | {short_features(f, o)} |")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="mode", required=True)
    r = sub.add_parser("reference", help="write the pinocchio reference for all robots")
    r.add_argument("--out", default=os.path.join(os.path.dirname(__file__),
                                                 "real_robots_reference.json"))
    c = sub.add_parser("compare", help="compare `aerotail inspect URDF --json` with it")
    c.add_argument("--aerotail", required=True, help="the aerotail binary")
    c.add_argument("--reference", default=os.path.join(os.path.dirname(__file__),
                                                       "real_robots_reference.json"))
    c.add_argument("--robot", action="append", help="only this robot id (repeatable)")
    c.add_argument("--no-joints", action="store_true", help="do not compare the joints")
    c.add_argument("--max-details", type=int, default=8, help="failures printed per robot")
    sub.add_parser("table", help="print the README's table of the robots")
    args = ap.parse_args(argv)
    return {"reference": cmd_reference, "compare": cmd_compare, "table": cmd_table}[args.mode](
        args)


if __name__ == "__main__":
    sys.exit(main())
