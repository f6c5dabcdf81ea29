#!/usr/bin/env python3
"""Does Cargo.toml's rust-version tell the truth for each feature set?

For each feature set it takes every package the build compiles (normal and build dependencies,
as `cargo tree` resolves them from Cargo.lock) and the highest rust-version any of them
declares. The lean library, the default build (command line and reports) must need no newer
Rust than Cargo.toml declares, and must need exactly it (a lower claim would be a lie, a higher
one needless). The Bevy feature sets are reported: bevy 0.20 declares a newer Rust than it
needs, so they are built with --ignore-rust-version (README.md, .cargo/config.toml).

The real check is CI's build with that toolchain (`cargo +VERSION check`, .ci/run); this script
says which crate sets the floor. Exit 1 if the claim is wrong.
"""
import json
import subprocess
import sys
import tomllib

TARGET = "x86_64-unknown-linux-gnu"
SETS = [
    ("lean (default-features = false)", ["--no-default-features"], True),
    ("default (cli, report)", [], True),
    ("bevy", ["--features", "bevy"], False),
    ("viewer", ["--features", "viewer"], False),
]


def version(v):
    parts = [int(x) for x in v.split(".")]
    return tuple(parts + [0] * (3 - len(parts)))


def main():
    with open("Cargo.toml", "rb") as f:
        declared = tomllib.load(f)["package"]["rust-version"]
    meta = json.loads(
        subprocess.check_output(
            ["cargo", "metadata", "--format-version", "1", "--all-features", "--locked"],
            stderr=subprocess.DEVNULL,
        )
    )
    rust = {(p["name"], p["version"]): p.get("rust_version") for p in meta["packages"]}
    ok = True
    for name, args, binding in SETS:
        tree = subprocess.check_output(
            ["cargo", "tree", "--locked", "-e", "normal,build", "--prefix", "none",
             "-f", "{p}", "--target", TARGET] + args,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        packages = set()
        for line in tree.splitlines():
            fields = line.split()
            if len(fields) >= 2 and fields[0] != "aerotail":
                packages.add((fields[0], fields[1].lstrip("v")))
        floor = max(
            ((version(rust[p]), rust[p], p) for p in packages if rust.get(p)),
            default=((0, 0, 0), "none", ("-", "-")),
        )
        (_, need, (crate, crate_version)) = floor
        verdict = "ok"
        if binding and version(need) != version(declared):
            verdict = f"WRONG: Cargo.toml says {declared}"
            ok = False
        elif not binding:
            verdict = "built with --ignore-rust-version"
        print(f"{name:34} {len(packages):4} crates, needs Rust {need:7} ({crate} {crate_version}): {verdict}")
    print(f"Cargo.toml rust-version = {declared}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
