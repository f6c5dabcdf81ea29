#!/usr/bin/env python3
"""Hostile inputs against the `aerotail` binary: every one must end in success or in a clear
error, never a panic, an abort (a signal), a hang, or a non-finite number in an output that
exited 0.

    cargo build --release
    python3 scripts/hostile.py [--aerotail target/release/aerotail] [--jobs 2] [--timeout 120]

It writes its inputs and outputs under out/hostile/ and prints a table by class: how many
inputs, how many succeeded, how many were refused with an error, and the failures (panic,
signal, hang, NaN with exit 0, an error that names nothing). Exit status 1 if any failed.

The truth classes (issue 32) also hold each input to its expected exit code (README: 0 done and
balanced, 1 an error, 2 usage, 3 ran and not balanced) and, where given, to a phrase its stderr
must hold: output ownership, special files, closed and full standard output, repeated flags,
numbers beyond single precision, step counts and the messages of graft, balance, design and the
scene kinds. They are built here (truth_cases) and read from scripts/hostile/*.jsonl, one JSON
object a line: {"cls", "label", "args", "expect_exit": [codes], "stderr_has"?: text,
"setup"?: [[args] or "shell line", ...] run first (in a shell line `aerotail` is the binary), "stdout"?: "closed" | "full",
"special"?: {"path", "kind": "fifo" | "dir" | "file"}, "unchanged"?: path, "urdf_text"?: a
URDF written to r.urdf and passed for the argument ROBOT, "urdf_chain"?: {"n", "type"}, a chain
of n joints of that type passed the same way}. In args, OUT is a
fresh output directory of the input's own, and paths are relative to the repository root.
"""

import argparse
import concurrent.futures as cf
import csv
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "out" / "hostile"
URDF = ROOT / "urdf" / "monopod_aerotail.urdf"

NUMBERS = ["nan", "inf", "-inf", "-1.0", "0.0", "1e-300", "1e300", "1e6", "4294967295", '"x"']

PLANAR_BASE = {
    "robot": {"leg_mass_kg": "0.0", "leg_half_length_m": "0.0406", "body_mass_kg": "0.02",
              "gravity_m_s2": "9.81"},
    "tails.t": {"kind": '"mass-drag"', "mass_kg": "0.001", "half_length_m": "0.05",
                "rotor_mass_kg": "0.0", "rotor_inertia_kg_m2": "0.0", "inducer_area_m2": "5e-4",
                "inducer_count": "2", "cd_front": "2.0", "cd_back": "2.0"},
    "air": {"density_kg_m3": "1.225"},
    "controller": {"kp": "16.34", "kd": "3.99", "max_torque_nm": "0.5",
                   "max_speed_rad_s": "1000.0"},
    "run": {"correction_deg": "30", "duration_s": "0.5", "dt_s": "1e-4"},
}

RAPIER_BASE = {
    "tails.t": {"kind": '"mass-drag"', "urdf": f'"{URDF}"'},
    "run": {"correction_deg": "30", "duration_s": "0.3", "dt_s": "1e-4"},
    "rapier": {"base": '"contact"', "dt_s": "1e-3", "solver_iterations": "1", "friction": "1.0",
               "pillar_half_width_m": "0.02", "fall_tilt_deg": "60",
               "push_every_s": "0.1", "push_impulse_n_s": "0.001"},
}

TWO_AXIS_BASE = {
    "tails.t": {"kind": '"mass-drag"', "urdf": f'"{ROOT / "urdf" / "monopod_aerotail_2tails.urdf"}"'},
    "run": {"duration_s": "0.2", "dt_s": "1e-4"},
    "two_axis": {"tilt_deg": "30", "azimuth_deg": "45", "dt_s": "1e-3", "solver_iterations": "2",
                 "friction": "1.0", "fall_tilt_deg": "70"},
}

STANDALONE_BASE = {
    "tails.t": {"kind": '"mass-drag"', "mass_kg": "0.01", "half_length_m": "0.05",
                "inducer_area_m2": "5e-4"},
    "controller": {"kind": '"constant-torque"', "torque_nm": "0.01"},
    "run": {"mode": '"standalone"', "duration_s": "0.3", "dt_s": "1e-4"},
    "rapier": {"dt_s": "1e-3"},
}


def toml(tables):
    out = []
    for name, keys in tables.items():
        out.append(f"[{name}]")
        out += [f"{k} = {v}" for k, v in keys.items()]
    return "\n".join(out) + "\n"


def scene_cases():
    cases = []
    for label, base, engine in [("planar", PLANAR_BASE, "planar"), ("rapier", RAPIER_BASE, "both"),
                                ("standalone", STANDALONE_BASE, "both"),
                                ("two-axis", TWO_AXIS_BASE, "both")]:
        for table, keys in base.items():
            for key, good in keys.items():
                if good.startswith('"'):
                    continue
                for v in NUMBERS:
                    t = {n: dict(k) for n, k in base.items()}
                    t[table][key] = v
                    cases.append((f"scene {label}", f"{table}.{key} = {v}", toml(t), engine))
    # Structure: unknown keys, wrong types, missing or empty sections, garbage.
    weird = [
        "", "\x00\x01\x02", "[run]\n", "[tails]\n", "name = 3\n", "[tails.t]\nkind = \"warp\"\n",
        toml(PLANAR_BASE) + "[run2]\nx = 1\n", toml(PLANAR_BASE) + "bogus = 1\n",
        toml(PLANAR_BASE).replace("[run]", "[run]\nbogus = 2"),
        toml(PLANAR_BASE) + "[sweep]\nparameter = \"correction_deg\"\nvalues = []\n",
        toml(PLANAR_BASE) + "[sweep]\nparameter = \"correction_deg\"\nvalues = [nan, 1e300]\n",
        toml(PLANAR_BASE) + "[sweep]\nparameter = \"warp\"\nvalues = [1]\n",
        toml(PLANAR_BASE).replace('"mass-drag"', '"aerotail"'),
        toml(RAPIER_BASE).replace(str(URDF), "/nonexistent.urdf"),
        toml(RAPIER_BASE).replace(str(URDF), str(ROOT / "README.md")),
        toml(RAPIER_BASE).replace('"contact"', '"floating"'),
        toml(RAPIER_BASE) + "pushes = [{ time_s = nan, impulse_n_s = 1 }]\n",
        toml(RAPIER_BASE) + "pushes = [{ time_s = 0.1, impulse_n_s = 1e300 }]\n",
        toml(RAPIER_BASE) + "pushes = [{ time_s = -1, impulse_n_s = 0.01 }]\n",
        toml(TWO_AXIS_BASE) + "pushes = [{ time_s = 0.1, impulse_n_s = [nan, 0, 0] }]\n",
        toml(TWO_AXIS_BASE) + "gust = { start_s = 0, duration_s = 0, peak_m_s = [0, 1, 0] }\n",
        toml(TWO_AXIS_BASE) + 'compensation = "warp"\n',
        toml(TWO_AXIS_BASE) + "[rapier]\nbase = \"contact\"\n",
        toml(TWO_AXIS_BASE).replace("monopod_aerotail_2tails", "monopod_aerotail"),
        "x" * 5_000_000, "[" * 100_000, "a = " + "[" * 100_000,
        toml(PLANAR_BASE).replace("0.5", "1e300"), toml(PLANAR_BASE).replace("1e-4", "1e-12"),
    ]
    for i, text in enumerate(weird):
        cases.append(("scene structure", f"structure #{i}", text, "both"))
    return cases


def urdf_cases():
    xml = URDF.read_text()
    cases = []
    attrs = ["value", "ixx", "iyy", "izz", "ixy", "xyz", "rpy", "area_m2", "lever_m", "cd_front",
             "radius", "length", "size"]
    values = ["nan", "inf", "-1", "0", "1e300", "", "1 2", "a"]
    for a in attrs:
        for occurrence in (0, 2):
            for v in values:
                matches = list(re.finditer(rf'\b{a}="[^"]*"', xml))
                if occurrence >= len(matches):
                    continue
                m = matches[occurrence]
                mutated = xml[:m.start()] + f'{a}="{v}"' + xml[m.end():]
                cases.append(("urdf attribute", f"{a}#{occurrence} = {v!r}", mutated, None))
    deep = "<robot name=\"r\">" + "<a>" * 40_000 + "</a>" * 40_000 + "</robot>"
    chain = ['<robot name="c">'] + [
        f'<link name="l{i}"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" '
        f'iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>' for i in range(20_000)] + [
        f'<joint name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/></joint>'
        for i in range(19_999)] + ["</robot>"]
    laughs = ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
              + "".join(f'<!ENTITY {chr(98 + i)} "{("&" + chr(97 + i) + ";") * 10}">'
                        for i in range(8))
              + ']><robot name="&i;"><link name="a"/></robot>')
    structural = [
        "", "not xml", "<robot/>", deep, "\n".join(chain), laughs,
        xml.replace('<child link="body"', '<child link="nowhere"'),
        xml.replace("</robot>", '<joint name="loop" type="fixed"><parent link="tail"/>'
                    '<child link="leg"/></joint></robot>'),
        xml.replace("</robot>", '<link name="orphan"/></robot>'),
        xml.replace('type="continuous"', 'type="warp"'),
        xml.replace('type="continuous"', 'type="revolute"'),
        xml.encode("utf-16").decode("latin-1"),
        xml.replace("<mass", "<mass value=\"1\" value2=\"1\"", 1),
    ]
    for i, text in enumerate(structural):
        cases.append(("urdf structure", f"structure #{i}", text, None))
    return cases


def sweep_cases():
    base = toml(PLANAR_BASE).replace('duration_s = 0.5', 'duration_s = 0.2')
    grids = [
        '"run.correction_deg" = [nan]', '"run.correction_deg" = []', '"run.correction_deg" = [inf, 1]',
        '"run.duration_s.x" = [1]', '"grid.a" = [1]', '"" = [1]', '"a" = [1]', '"tails" = [1]',
        "\n".join(f'"run.k{i}" = [1,2,3,4,5,6,7,8,9,10]' for i in range(7)),
        '"tails.t.inducer_count" = [0.5, 1e30]', '"run.dt_s" = [1e-12, -1, 0]',
        '"tails.t.mass_kg" = [1e300, -1, 0.001]', '"robot.body_mass_kg" = [0, 1e-300, 1e6]',
        '"controller.kp" = [1e12, 16]', '"run.correction_deg" = [0, 180, 359.9, 720]',
        '"tails.t.half_length_m" = [1e-9, 1e3]\n"tails.t.inducer_area_m2" = [1e-12, 1e4]',
    ]
    cases = [("sweep grid", g.splitlines()[0][:60], base + "[grid]\n" + g + "\n", None)
             for g in grids]
    # [design] scenes (issue 25): bad keys refused by name; bad grid values become rows.
    design = '[design]\nbody_mass_kg = 0.02\ntilt_deg = 30\nmax_torque_nm = 0.05\nkinds = ["rw"]\n'
    for extra in ['budget_fraction = -1', 'tilt_deg = 180', 'motor = "nema17"', 'kinds = []',
                  'kinds = ["wing"]', 'torque_to_gravity = 2', 'height_m = nan', 'frobnicate = 1',
                  'max_half_length_fraction = 0']:
        text = design.replace('tilt_deg = 30\n', '') if extra.startswith('tilt_deg') else design
        text = text.replace('max_torque_nm = 0.05\n', '') if extra.startswith('motor') else text
        cases.append(("sweep design", extra, text + extra + "\n", None))
    for g in ['"design.body_mass_kg" = [0, -1, nan]', '"design.body_mass_kg" = [1e300]',
              '"design.tilt_deg" = [0, 179.9]', '"tails.t.mass_kg" = [1]']:
        cases.append(("sweep design", g, design + "[grid]\n" + g + "\n", None))
    return cases


# Forged and foreign sweep directories (issue 22): a sweep runs, then its directory is
# tampered with, then it is resumed (`sweep`) or merged (`merge`). Each must be refused: an
# exit 0 here is a wrong table, not a clear error.
def _rows(d):
    import json
    return [json.loads(l) for l in (d / "journal.jsonl").read_text().splitlines() if l]


def _write_rows(d, rows):
    import json
    (d / "journal.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))


def _tamper(d, name):
    rows = _rows(d)
    r0 = dict(rows[0])
    if name == "foreign tail":
        rows[0] = {**r0, "tail": "rw"}
    elif name == "foreign parameter":
        rows[0] = {**r0, "params": {**r0["params"], "run.correction_deg": 77.0}}
    elif name == "index past the sweep":
        rows.append({**r0, "index": 57})
    elif name == "two rows for one case":
        rows.append({**r0, "outcome": "fell"})
    elif name == "made-up parameter keys":
        rows[0] = {**r0, "params": {**r0["params"], **{f"k{i}": 1.0 for i in range(200)}}}
    elif name == "huge error on a balanced row":
        rows[0] = {**r0, "error": "x" * 100_000}
    elif name == "journal without sweep.json":
        (d / "sweep.json").unlink()
        return
    elif name == "journal symlink":
        outside = d.parent / "outside.jsonl"
        outside.write_text("")
        (d / "journal.jsonl").unlink()
        (d / "journal.jsonl").symlink_to(outside)
        return
    _write_rows(d, rows)


FORGERIES = ["foreign tail", "foreign parameter", "index past the sweep",
             "two rows for one case", "made-up parameter keys", "huge error on a balanced row",
             "journal without sweep.json", "journal symlink"]


def forged_cases():
    base = toml(PLANAR_BASE).replace("duration_s = 0.5", "duration_s = 0.05")
    base = base.replace("correction_deg = 30\n", "")
    scene = base + '[grid]\n"run.correction_deg" = [10, 20, 30]\n'
    cases = [("sweep forged", f"{mode}: {f}", (scene, f, mode), None)
             for f in FORGERIES for mode in ("resume", "merge")]
    cases.append(("sweep forged", "merge over another sweep",
                  (scene, "other sweep at --out", "merge"), None))
    return cases


def run_forged(d, payload, binary, timeout):
    scene, forgery, mode = payload
    f = d / "scene.toml"
    f.write_text(scene)
    out = d / "out"
    setup = subprocess.run([binary, "sweep", str(f), "--jobs", "1", "--out", str(out)],
                           capture_output=True, timeout=timeout, cwd=d)
    if setup.returncode != 0:
        return None, "setup sweep failed: " + setup.stderr.decode(errors="replace")[-200:]
    merged = d / "merged"
    if forgery == "other sweep at --out":
        other = d / "other.toml"
        other.write_text(scene.replace("[10, 20, 30]", "[40, 50]"))
        subprocess.run([binary, "sweep", str(other), "--jobs", "1", "--out", str(merged)],
                       capture_output=True, timeout=timeout, cwd=d)
    else:
        _tamper(out, forgery)
    if mode == "resume":
        args = ["sweep", str(f), "--jobs", "1", "--out", str(out)]
    else:
        args = ["merge", str(out), "--out", str(merged)]
    return subprocess.run([binary] + args, capture_output=True, timeout=timeout, cwd=d), ""


def cli_cases():
    cases = []
    for flag in ["--tail-mass", "--tail-inertia", "--body-mass", "--body-radius", "--leg-length", "--leg-mass",
                 "--tail-half-length", "--inducer-area", "--cd-front", "--cd-back",
                 "--inducer-span", "--inducer-span-samples"]:
        for v in ["nan", "inf", "-1", "0", "1e300", "x", "-0.01"]:
            cases.append(("cli urdf flags", f"urdf {flag} {v}", ["urdf", "--tail-kind",
                                                                 "aerotail", flag, v], None))
    # The two-tail robot's own flags (issue 15), with --tails 2.
    for flag in ["--tails", "--foot-radius", "--roll-tail-height"]:
        for v in ["nan", "inf", "-1", "0", "1e300", "x", "-0.01", "3"]:
            cases.append(("cli urdf flags", f"urdf --tails 2 {flag} {v}",
                          ["urdf", "--tail-kind", "aerotail", "--tails", "2", flag, v], None))
    for args in [["two-axis", "--tilt-deg", "nan"], ["two-axis", "--tilt-deg", "95"],
                 ["two-axis", "--duration-s", "0"], ["two-axis", "--pushes-s", "-1"],
                 ["two-axis", "--out", "/dev/null/x"]]:
        cases.append(("cli commands", " ".join(args), args, None))
    two = str(ROOT / "urdf" / "monopod_aerotail_2tails.urdf")
    for extra in [["--support", "nope"], ["--support", ","], ["--support", "foot,foot"],
                  ["--support", "foot", "--tilt-deg", "nan"], ["--support", "foot", "--tilt-deg", "95"],
                  ["--support", "foot", "--azimuth-deg", "inf"], ["--support", "foot", "--dt-s", "0"],
                  ["--support", "foot", "--dt-s", "nan"], ["--support", "foot", "--duration-s", "-1"],
                  ["--support", "foot", "--pushes-s", "nan"], ["--support", "foot", "--push-n-s", "-1"],
                  ["--support", "foot", "--joint", "tail_joint=1"], ["--support", "foot", "--joint", "a=nan"],
                  ["--support", "foot", "--tail", "nope"], ["--support", "foot", "--max-torque", "0"],
                  ["--support", "foot,body"], ["--support", "leg"]]:
        args = ["balance", two, "--out", "/tmp/hostile-balance"] + extra
        cases.append(("cli commands", " ".join(a.replace(str(ROOT) + "/", "") for a in args),
                      args, None))
    # aerotail design's flags (issue 25): each bad number refused by name, or an answer.
    base = ["design", "--body-mass", "0.02", "--height", "0.0812", "--tilt-deg", "30",
            "--max-torque", "0.02", "--no-3d", "--out", "OUT"]
    for flag in ["--body-mass", "--height", "--tilt-deg", "--max-torque", "--budget-kg",
                 "--max-half-length", "--duration-s", "--gears"]:
        for v in ["nan", "inf", "-1", "0", "1e300", "x"]:
            args = [a for a in base]
            if flag in args:
                args[args.index(flag) + 1] = v
            else:
                args += [flag, v]
            cases.append(("cli design", "design " + flag + " " + v, args, None))
    a1 = str(ROOT / "scenes" / "rapier" / "robots" / "a1_tail.urdf")
    for extra in [["--motor", "nema17"], ["--motor", ""], ["--robot", "/nonexistent.urdf", "--support", "a,b"],
                  ["--robot", a1, "--support", "FL_foot"], ["--robot", a1, "--support", "nope,RR_foot"],
                  ["--robot", str(ROOT / "README.md"), "--support", "a,b"], ["--robot", a1]]:
        args = ["design", "--tilt-deg", "10", "--no-3d", "--out", "OUT"] + extra
        if "--motor" not in extra:
            args += ["--max-torque", "1"]
        cases.append(("cli design", " ".join(a.replace(str(ROOT) + "/", "") for a in args), args, None))
    scene = str(ROOT / "scenes" / "rapier" / "example_pinned_aerotail.toml")
    for args in [["bench", scene, "--runs", "0"], ["bench", scene, "--steps", "0"],
                 ["bench", scene, "--runs", "-1"], ["bench", scene, "--steps", "1e9"],
                 ["bench", scene, "--runs", "1", "--steps", "100000000000"],
                 ["run", "/nonexistent.toml"], ["run", scene, "--engine", "warp"],
                 ["run", scene, "--tail", "nope"], ["inspect", "/nonexistent.urdf"],
                 ["inspect", str(ROOT / "README.md")], ["paper", "--set", "warp"],
                 ["run", scene, "--out", "/dev/null/x"], ["run", scene, "--out", str(URDF)],
                 ["frobnicate"], ["run"], ["urdf", "-o", "/dev/null/x.urdf"]]:
        cases.append(("cli commands", " ".join(a.replace(str(ROOT) + "/", "") for a in args),
                      args, None))
    return cases


FINITE_FAIL = re.compile(r"\b(NaN|nan|-?inf|Infinity)\b")


def truth_cases():
    """Output ownership, special files, pipes and exit codes, built from the commands."""
    cases = []
    quick = {
        "run": ["run", "scenes/paper/fig6_example.toml", "--tail", "aerotail", "--out", "OUT"],
        "balance": ["balance", "urdf/monopod_aerotail_2tails.urdf", "--support", "foot",
                    "--duration-s", "0.2", "--tilt-deg", "0.5", "--out", "OUT"],
        "design": ["design", "--body-mass", "0.02", "--height", "0.0812", "--tilt-deg", "30",
                   "--max-torque", "0.02", "--no-3d", "--out", "OUT"],
        "sweep": ["sweep", "/nonexistent.toml", "--out", "OUT"],
        "merge": ["merge", "/nonexistent-shard", "--out", "OUT"],
        "two-axis": ["two-axis", "--tilt-deg", "nan", "--out", "OUT"],
        "paper": ["paper", "--out", "OUT"],
    }
    # Output ownership: a directory that one command wrote refuses every other command, at
    # once, naming both.
    owners = [
        ("run", quick["run"]),
        ("balance", quick["balance"]),
        ("design", quick["design"]),
        ("sweep", ["sweep", "scenes/paper/fig6_example.toml", "--jobs", "1", "--out", "OUT"]),
        ("two-axis", ["two-axis", "--tilts", "5", "--azimuths", "0", "--duration-s", "0.2",
                      "--pushes-s", "0.2", "--out", "OUT"]),
        ("paper", ["paper", "--out", "OUT"]),
    ]
    for owner, setup in owners:
        for intruder, args in quick.items():
            if owner == intruder:
                continue
            cases.append({"cls": "truth ownership", "label": f"{intruder} into {owner}'s --out",
                          "setup": [setup], "args": args, "expect_exit": [1],
                          "stderr_has": f"holds the output of `aerotail {owner}`"})
    # A command refused on its input makes no directory, so it claims none.
    for name, args in [("run", ["run", "/nonexistent.toml", "--out", "OUT"]),
                       ("balance", ["balance", "/nonexistent.urdf", "--support", "foot",
                                    "--out", "OUT"]),
                       ("two-axis", ["two-axis", "--tilt-deg", "nan", "--out", "OUT"])]:
        cases.append({"cls": "truth ownership", "label": f"run after a refused {name}",
                      "setup": [args], "args": quick["run"], "expect_exit": [0]})
    # The same command from other inputs, once complete: refused; from the same inputs: taken.
    other = {
        "run": ["run", "scenes/paper/fig6_example.toml", "--tail", "aerotail", "--engine",
                "both", "--out", "OUT"],
        "balance": ["balance", "urdf/monopod_aerotail_2tails.urdf", "--support", "foot",
                    "--duration-s", "0.2", "--tilt-deg", "0.25", "--out", "OUT"],
        "design": ["design", "--body-mass", "0.02", "--height", "0.0812", "--tilt-deg", "25",
                   "--max-torque", "0.02", "--no-3d", "--out", "OUT"],
    }
    for name, args in other.items():
        cases.append({"cls": "truth ownership", "label": f"{name} from other inputs",
                      "setup": [quick[name]], "args": args, "expect_exit": [1],
                      "stderr_has": "from other inputs"})
        cases.append({"cls": "truth ownership", "label": f"{name} again from the same inputs",
                      "setup": [quick[name]], "args": quick[name], "expect_exit": [0]})
    # A record that is not a regular file, or not a record.
    for kind in ["dir", "fifo", "file"]:
        cases.append({"cls": "truth ownership", "label": f"a record that is a {kind}",
                      "special": {"path": "OUT/.aerotail-output.json", "kind": kind},
                      "args": quick["run"], "expect_exit": [1],
                      "stderr_has": ".aerotail-output.json"})
    # Output paths that are not regular files: never replaced.
    for cmd in [["urdf"], ["graft", "tests/fixtures/real_robots/a1/a1.urdf", "--link", "trunk"],
                ["urdf", "--tail-kind", "aerotail", "--tails", "2"]]:
        name = " ".join(cmd[:1])
        cases.append({"cls": "truth special files", "label": f"{name} -o /dev/full",
                      "args": cmd + ["-o", "/dev/full"], "expect_exit": [1],
                      "stderr_has": "No space left", "unchanged": "/dev/full"})
        cases.append({"cls": "truth special files", "label": f"{name} -o /dev/null",
                      "args": cmd + ["-o", "/dev/null"], "expect_exit": [0],
                      "unchanged": "/dev/null"})
        cases.append({"cls": "truth special files", "label": f"{name} -o -",
                      "args": cmd + ["-o", "-"], "expect_exit": [0]})
        cases.append({"cls": "truth special files", "label": f"{name} -o a directory",
                      "special": {"path": "OUT/dir.urdf", "kind": "dir"},
                      "args": cmd + ["-o", "OUT/dir.urdf"], "expect_exit": [1],
                      "stderr_has": "is a directory"})
        cases.append({"cls": "truth special files", "label": f"{name} -o /dev/stdout",
                      "args": cmd + ["-o", "/dev/stdout"], "expect_exit": [0],
                      "unchanged": "/dev/stdout"})
        cases.append({"cls": "truth special files", "label": f"{name} -o FIFO with a reader",
                      "special": {"path": "OUT/pipe", "kind": "fifo", "reader": True},
                      "args": cmd + ["-o", "OUT/pipe"], "expect_exit": [0]})
    # Standard output closed before the first line, or full: no panic; 0 and 1.
    printing = [
        quick["run"], quick["balance"], quick["design"],
        ["inspect", "urdf/monopod_aerotail.urdf"], ["inspect", "urdf/monopod_aerotail.urdf", "--json"],
        ["urdf"], ["graft", "tests/fixtures/real_robots/a1/a1.urdf", "--link", "trunk"],
        ["bench", "scenes/rapier/example_pinned_aerotail.toml", "--runs", "1", "--steps", "10"],
        ["sweep", "scenes/paper/fig6_example.toml", "--jobs", "1", "--out", "OUT"],
        ["two-axis", "--tilts", "5", "--azimuths", "0", "--duration-s", "0.2", "--pushes-s",
         "0.2", "--out", "OUT"],
    ]
    for args in printing:
        label = " ".join(a for a in args if a != "OUT")[:70]
        cases.append({"cls": "truth pipes", "label": f"{label} | head", "args": args,
                      "stdout": "closed", "expect_exit": [0, 3]})
        cases.append({"cls": "truth pipes", "label": f"{label} > /dev/full", "args": args,
                      "stdout": "full", "expect_exit": [1], "stderr_has": "standard output"})
    # Exit codes: usage is 2; a fall is 3.
    for args in [["balance"], ["design", "--frob"], ["run"], ["graft"], ["sweep", "x"],
                 ["bench"], ["inspect"], ["merge", "--out", "OUT"]]:
        cases.append({"cls": "truth exit codes", "label": " ".join(args) + " (usage)",
                      "args": args, "expect_exit": [2]})
    cases.append({"cls": "truth exit codes", "label": "balance from 30 deg on a 1e-5 N m motor",
                  "args": ["balance", "urdf/monopod_aerotail_2tails.urdf", "--support", "foot",
                           "--tilt-deg", "30", "--max-torque", "1e-5", "--duration-s", "1",
                           "--out", "OUT"], "expect_exit": [3]})
    for path in sorted((ROOT / "scripts" / "hostile").glob("*.jsonl")):
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if line.strip():
                try:
                    case = __import__("json").loads(line)
                except ValueError as e:
                    raise SystemExit(f"{path}:{n}: {e}")
                cases.append(case)
    return [(c["cls"], c["label"], c, None) for c in cases]


def _chain(n, kind):
    """A URDF of n joints of one kind in a chain of unit links."""
    inertial = ('<inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" '
                'iyz="0" izz="1e-4"/></inertial>')
    parts = ['<robot name="chain">'] + [f'<link name="l{i}">{inertial}</link>' for i in range(n + 1)]
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if kind in ("revolute", "prismatic") else ""
    parts += [f'<joint name="j{i}" type="{kind}"><parent link="l{i}"/><child link="l{i + 1}"/>'
              f'<origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>{limit}</joint>' for i in range(n)]
    return "\n".join(parts + ["</robot>"]) + "\n"


def _fill(args, d):
    return [str(d / "out") + a[3:] if a.startswith("OUT") else a for a in args]


def run_truth(d, case, binary, timeout):
    """Runs one truth case in folder d: its setup, its special file, the command; the outcome."""
    cls, label = case["cls"], case["label"]
    for setup in case.get("setup", []):
        if isinstance(setup, str):
            # A shell line: `aerotail` is the binary, OUT the input's output directory.
            line = re.sub(r"\bOUT\b", str(d / "out"), setup)
            line = re.sub(r"^aerotail\b", binary, line)
            subprocess.run(line, shell=True, capture_output=True, timeout=timeout, cwd=ROOT)
        else:
            subprocess.run([binary] + _fill(setup, d), capture_output=True, timeout=timeout,
                           cwd=ROOT)
    special = case.get("special")
    reader = None
    if special:
        p = Path(_fill([special["path"]], d)[0])
        p.parent.mkdir(parents=True, exist_ok=True)
        if special["kind"] == "dir":
            p.mkdir()
        elif special["kind"] == "fifo":
            os.mkfifo(p)
            if special.get("reader"):
                reader = subprocess.Popen(["cat", str(p)], stdout=subprocess.DEVNULL)
        else:
            p.write_text("not a record")
    robot = None
    if "urdf_text" in case:
        robot = d / "r.urdf"
        robot.write_text(case["urdf_text"], errors="surrogateescape")
    elif "urdf_chain" in case:
        robot = d / "r.urdf"
        robot.write_text(_chain(case["urdf_chain"]["n"], case["urdf_chain"]["type"]))
    unchanged = case.get("unchanged")
    before = os.stat(unchanged).st_mode if unchanged and os.path.exists(unchanged) else None
    args = [binary] + [str(robot) if a == "ROBOT" and robot else a for a in _fill(case["args"], d)]
    mode = case.get("stdout")
    try:
        if mode == "closed":
            child = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)
            child.stdout.close()
            _, err_bytes = child.communicate(timeout=timeout)
            code = child.returncode
        elif mode == "full":
            with open("/dev/full", "w") as full:
                p = subprocess.run(args, stdout=full, stderr=subprocess.PIPE, timeout=timeout, cwd=ROOT)
            code, err_bytes = p.returncode, p.stderr
        else:
            p = subprocess.run(args, capture_output=True, timeout=timeout, cwd=ROOT)
            code, err_bytes = p.returncode, p.stderr
    except subprocess.TimeoutExpired:
        return cls, label, "hang", ""
    finally:
        if reader:
            reader.wait(timeout=timeout)
    err = err_bytes.decode(errors="replace")
    if unchanged and before is not None and os.stat(unchanged).st_mode != before:
        return cls, label, f"replaced {unchanged}", ""
    if code < 0:
        return cls, label, f"signal {-code}", err[-300:]
    if "panicked" in err:
        return cls, label, "panic", err[-300:]
    if code not in case["expect_exit"]:
        return cls, label, f"exit {code}, expected {case['expect_exit']}", err.strip()[-300:]
    want = case.get("stderr_has")
    if want and want not in err:
        return cls, label, f"stderr lacks `{want}`", err.strip()[-300:]
    if code in (0, 3):
        # Ran (balanced, or not: exit 3 says so on stdout); no non-finite number in its files.
        for out in list((d / "out").glob("*.json")) + list((d / "out").glob("*.md")):
            if FINITE_FAIL.search(re.sub(r'"error": ?"(\\.|[^"\\])*"', "", out.read_text(errors="replace"))):
                return cls, label, "non-finite output with exit 0", out.name
        return cls, label, "ok", ""
    if code != 2 and len(err.strip()) < 10:
        return cls, label, "error without a message", err
    return cls, label, "refused", err.strip().splitlines()[-1][:200] if err.strip() else ""


def run_one(i, cls, label, payload, engine, binary, timeout):
    d = OUT / f"{i:04d}"
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    if isinstance(payload, dict):
        return run_truth(d, payload, binary, timeout)
    if cls == "sweep forged":
        try:
            p, why = run_forged(d, payload, binary, timeout)
        except subprocess.TimeoutExpired:
            return cls, label, "hang", ""
        if p is None:
            return cls, label, "setup failed", why
        err = p.stderr.decode(errors="replace")
        if p.returncode < 0:
            return cls, label, f"signal {-p.returncode}", err[-300:]
        if "panicked" in err:
            return cls, label, "panic", err[-300:]
        if p.returncode == 0:
            return cls, label, "accepted a forged or foreign directory with exit 0", ""
        if len(err.strip()) < 10:
            return cls, label, "error without a message", err
        return cls, label, "refused", err.strip().splitlines()[-1][:200]
    if cls.startswith("sweep"):
        f = d / "scene.toml"
        f.write_text(payload)
        args = ["sweep", str(f), "--jobs", "1", "--out", str(d / "out")]
    elif cls.startswith("scene"):
        f = d / "scene.toml"
        f.write_text(payload)
        args = ["run", str(f), "--engine", engine, "--out", str(d / "out")]
    elif cls.startswith("urdf"):
        f = d / "robot.urdf"
        f.write_text(payload, errors="surrogateescape")
        args = ["inspect", str(f)]
    else:
        args = [a if a != "OUT" else str(d) for a in payload]
    try:
        p = subprocess.run([binary] + args, capture_output=True, timeout=timeout, cwd=d)
    except subprocess.TimeoutExpired:
        return cls, label, "hang", ""
    err = p.stderr.decode(errors="replace")
    if p.returncode < 0:
        return cls, label, f"signal {-p.returncode}", err[-300:]
    if "panicked" in err:
        return cls, label, "panic", err[-300:]
    if p.returncode in (0, 3):
        # Ran: balanced (0) or not (3, the robot fell: README's exit codes).
        bad = []
        for out in list((d / "out").glob("*.csv")) + list((d / "out").glob("*.json")):
            text = out.read_text(errors="replace")
            if out.name == "cases.csv":
                # Error messages may quote a NaN the input had: check the number cells only.
                rows = list(csv.reader(text.splitlines()))
                text = "\n".join(",".join(c for c, h in zip(r, rows[0]) if h != "error")
                                  for r in rows)
            elif out.name in ("cases.json", "journal.jsonl"):
                text = re.sub(r'"error": ?"(\\.|[^"\\])*"', "", text)
            if FINITE_FAIL.search(text):
                bad.append(out.name)
        if cls.startswith("cli urdf") and FINITE_FAIL.search(p.stdout.decode(errors="replace")):
            bad.append("stdout")
        if bad:
            return cls, label, "non-finite output with exit 0", ", ".join(bad)
        return cls, label, "ok", ""
    if len(err.strip()) < 10:
        return cls, label, "error without a message", err
    return cls, label, "refused", err.strip().splitlines()[-1][:200]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--aerotail", default=str(ROOT / "target" / "release" / "aerotail"))
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--verbose", action="store_true", help="print every refusal's message")
    ap.add_argument("--only", default="", help="only the classes whose name starts with this")
    a = ap.parse_args()
    cases = (scene_cases() + sweep_cases() + forged_cases() + urdf_cases() + cli_cases()
             + truth_cases())
    if a.only:
        cases = [c for c in cases if c[0].startswith(a.only)]
    OUT.mkdir(parents=True, exist_ok=True)
    with cf.ThreadPoolExecutor(a.jobs) as ex:
        results = list(ex.map(lambda x: run_one(x[0], *x[1], a.aerotail, a.timeout),
                              enumerate(cases)))
    classes = {}
    failures = []
    for cls, label, outcome, detail in results:
        row = classes.setdefault(cls, {"inputs": 0, "ok": 0, "refused": 0, "failed": 0})
        row["inputs"] += 1
        if outcome in ("ok", "refused"):
            row[outcome] += 1
            if a.verbose and outcome == "refused":
                print(f"  {cls}: {label}: {detail}")
        else:
            row["failed"] += 1
            failures.append((cls, label, outcome, detail))
    print(f"{'class':<20} {'inputs':>7} {'ran':>5} {'refused':>8} {'failed':>7}")
    for cls, r in classes.items():
        print(f"{cls:<20} {r['inputs']:>7} {r['ok']:>5} {r['refused']:>8} {r['failed']:>7}")
    total = {k: sum(r[k] for r in classes.values()) for k in ("inputs", "ok", "refused", "failed")}
    print(f"{'total':<20} {total['inputs']:>7} {total['ok']:>5} {total['refused']:>8} "
          f"{total['failed']:>7}")
    for f in failures:
        print("FAILED", *f, sep=" | ")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
