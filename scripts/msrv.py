#!/usr/bin/env python3
"""Does each crate's rust-version tell the truth?

For each workspace crate (and the Bevy crate's viewer feature set) it takes every package the
build compiles (normal and build dependencies, as `cargo tree` resolves them from Cargo.lock)
and the highest rust-version any of them declares. The crate must declare exactly that: a lower
claim would be a lie, a higher one needless. No crate is built with --ignore-rust-version.

The real check is CI's build with each floor's toolchain (`cargo +VERSION check -p CRATE`,
.ci/run); this script says which dependency sets each floor. Exit 1 if a claim is wrong.
With --print CRATE it prints that crate's declared rust-version and exits.
"""
import json
import subprocess
import sys

TARGET = "x86_64-unknown-linux-gnu"
# (crate, cargo tree arguments, what the set is)
SETS = [
    ("aerotail", [], "the plugin"),
    ("aerotail-lab", [], "the lab and the aerotail command"),
    ("bevy_aerotail", [], "the Bevy plugin, headless"),
    ("bevy_aerotail", ["--features", "viewer"], "the Bevy plugin with the viewer's renderer"),
]


def version(v):
    parts = [int(x) for x in v.split(".")]
    return tuple(parts + [0] * (3 - len(parts)))


def main():
    meta = json.loads(
        subprocess.check_output(
            ["cargo", "metadata", "--format-version", "1", "--all-features", "--locked"],
            stderr=subprocess.DEVNULL,
        )
    )
    members = set(meta["workspace_members"])
    declared = {p["name"]: p.get("rust_version") for p in meta["packages"] if p["id"] in members}
    if len(sys.argv) == 3 and sys.argv[1] == "--print":
        print(declared[sys.argv[2]])
        return 0
    rust = {(p["name"], p["version"]): p.get("rust_version") for p in meta["packages"]}
    ok = True
    for crate, args, what in SETS:
        tree = subprocess.check_output(
            ["cargo", "tree", "--locked", "-p", crate, "-e", "normal,build", "--prefix", "none",
             "-f", "{p}", "--target", TARGET] + args,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        packages = set()
        for line in tree.splitlines():
            fields = line.split()
            if len(fields) >= 2 and fields[0] not in declared:
                packages.add((fields[0], fields[1].lstrip("v")))
        floor = max(
            ((version(rust[p]), rust[p], p) for p in packages if rust.get(p)),
            default=((0, 0, 0), "none", ("-", "-")),
        )
        (_, need, (dep, dep_version)) = floor
        claim = declared[crate]
        verdict = "ok"
        if version(need) != version(claim):
            verdict = f"WRONG: {crate} says {claim}"
            ok = False
        label = f"{crate} {' '.join(args)}".strip()
        print(f"{label:34} {len(packages):4} crates, needs Rust {need:7} ({dep} {dep_version}), "
              f"declares {claim}: {verdict}  ({what})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
