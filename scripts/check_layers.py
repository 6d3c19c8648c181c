#!/usr/bin/env python3
"""Layering check: fails when a source file includes a header of a layer it may not use.

Every file of the tree is given a layer by its path relative to the repository root:
the first pattern of RULES that matches wins. ALLOWED then says, for each layer, which
layers its files may include. Every `#include "..."` of every C++ source under SCAN_DIRS
is resolved against INCLUDE_ROOTS (the first root that has the file wins); an include
that resolves to no file of the tree is third-party or system and is ignored, and so is
every `#include <...>` and every include inside a comment.

The layers, lowest first:
  msgs            the message types every layer shares
  base            utilities above the messages
  mcap            the MCAP file format
  digital_map     the digital map: OpenStreetMap and raster maps in a local frame
  engine          the dataflow engine (graph, registry, runtime)
  log             recording and replay, on the engine and the MCAP format
  cli             the command line, on the engine and its logs
  node_algorithm  the algorithms of nodes/ (perception, mapping, ...)
  driver          the sensor and simulator drivers of drivers/
  node_adapter    the files that wrap algorithms as engine nodes (*_node.cpp, register.hpp)
  driver_adapter  the files that wrap drivers as engine nodes
  tool            eval, training and command programs under nodes/ or drivers/
  composition     the binary's wiring (nodes/register_all.*, nodes/main.cpp)
  test            tests/, bench/, ...: not checked, but nothing below a tool includes them

Adding a rule: put a (pattern, layer) pair in RULES above the first rule that would
otherwise claim the path. Patterns are globs on the path relative to the root: `*` and
`?` stay within one path component, `**` matches any number of components, and
`{a,b}` is an alternative. A new layer also needs an entry in LAYERS and in ALLOWED.
A file that no rule matches is reported, so that a moved file cannot escape the check.

Usage: scripts/check_layers.py [--root DIR]   (exit 0: clean, 1: violations)
"""

from __future__ import annotations

import argparse
import posixpath
import re
import sys
from dataclasses import dataclass
from fnmatch import fnmatchcase
from pathlib import Path, PurePosixPath

# ---------------------------------------------------------------------------------------
# The rules.
# ---------------------------------------------------------------------------------------

LAYERS = (
    "msgs", "base", "mcap", "digital_map", "engine", "log", "cli", "node_algorithm", "driver",
    "node_adapter", "driver_adapter", "tool", "composition", "test",
)
ALL = frozenset(LAYERS)

# layer -> the layers its files may include.
ALLOWED = {
    # The binary's wiring is the one place that sees every library.
    "composition": ALL,
    # Tests are not checked as includers.
    "test": ALL,
    # Messages are the shared vocabulary: they depend on nothing of ours.
    "msgs": {"msgs"},
    # Base utilities know the messages and nothing else.
    "base": {"base", "msgs"},
    # The MCAP format is a file format: it knows no engine, so drivers can write it.
    "mcap": {"mcap", "base", "msgs"},
    # The digital map is data about the world that algorithms and drivers both read (the
    # localizer, the simulator): it knows neither of them, nor the engine.
    "digital_map": {"digital_map", "base", "msgs"},
    # The engine includes no domain: no log, CLI, node or driver header.
    "engine": {"engine", "base", "msgs"},
    # Recording and replay sit on the engine and the MCAP format.
    "log": {"log", "mcap", "engine", "base", "msgs"},
    # The command line drives the engine and its logs, never a node or driver directly.
    "cli": {"cli", "log", "mcap", "engine", "base", "msgs"},
    # A tool is a program: it may use every library, but not the binary's wiring.
    "tool": ALL - {"composition"},
    # A node adapter wraps its algorithms for the engine; it includes no driver.
    "node_adapter": {"node_adapter", "node_algorithm", "digital_map", "engine", "log", "mcap",
                     "base", "msgs"},
    # A driver adapter wraps its driver for the engine; it includes no algorithm.
    "driver_adapter": {"driver_adapter", "driver", "digital_map", "engine", "log", "mcap", "base",
                       "msgs"},
    # An algorithm includes no engine, log or driver header.
    "node_algorithm": {"node_algorithm", "digital_map", "base", "msgs"},
    # A driver includes no algorithm and no engine; it may write MCAP.
    "driver": {"driver", "digital_map", "mcap", "base", "msgs"},
}

# (pattern, layer), first match wins.
RULES = [
    # The binary's wiring, whose job is to include everything.
    ("nodes/{register_all.cpp,register_all.hpp,main.cpp}", "composition"),
    # Tests and tooling: unchecked, and no library may depend on them.
    ("{tests,bench,scripts,cmake,docs,graphs}/**", "test"),
    # The message types.
    ("engine/msgs/**", "msgs"),
    # The base utilities.
    ("engine/base/**", "base"),
    # The MCAP format, which lives in the log library but must not pull in the engine.
    ("engine/log/{include/navgraph/log/mcap.hpp,src/mcap_*}", "mcap"),
    # The engine proper.
    ("engine/{include,src}/**", "engine"),
    # The rest of the log library.
    ("engine/log/**", "log"),
    # The command line.
    ("engine/cli/**", "cli"),
    # Programs that live beside the libraries they evaluate or train.
    ("{nodes,drivers}/**/{tools,eval,training,commands}/**", "tool"),
    # The digital map (its own layer, below algorithms and drivers).
    ("nodes/digital_map/**", "digital_map"),
    # The engine-facing files of a node library.
    ("nodes/**/{*_node,*_nodes,register}.{cpp,hpp}", "node_adapter"),
    # The engine-facing files of a driver library.
    ("drivers/**/{*_node,*_nodes,register}.{cpp,hpp}", "driver_adapter"),
    # Everything else in nodes/ is algorithm.
    ("nodes/**", "node_algorithm"),
    # Everything else in drivers/ is driver.
    ("drivers/**", "driver"),
]

# Where `#include "x"` is looked for, after the including file's own directory, in order.
INCLUDE_ROOTS = (
    "nodes", "drivers", "engine/include", "engine/msgs/include", "engine/log/include",
    "engine/base/include", "engine/cli/include", "engine/cli", "tests",
)

SCAN_DIRS = ("engine", "nodes", "drivers")
SOURCE_SUFFIXES = (".cpp", ".hpp", ".h", ".cc")

UNASSIGNED = "unassigned"  # the layer of a file that no rule matches

# ---------------------------------------------------------------------------------------
# Path patterns.
# ---------------------------------------------------------------------------------------


def expand_braces(pattern: str) -> list[str]:
    """'a/{b,c}.{h,cpp}' -> ['a/b.h', 'a/b.cpp', 'a/c.h', 'a/c.cpp'] (no nesting)."""
    match = re.search(r"\{([^{}]*)\}", pattern)
    if not match:
        return [pattern]
    head, tail = pattern[:match.start()], pattern[match.end():]
    return [expanded
            for alternative in match.group(1).split(",")
            for expanded in expand_braces(head + alternative + tail)]


def match_parts(parts: tuple[str, ...], pattern: tuple[str, ...]) -> bool:
    """Matches path components against pattern components; '**' spans any number."""
    if not pattern:
        return not parts
    if pattern[0] == "**":
        return any(match_parts(parts[i:], pattern[1:]) for i in range(len(parts) + 1))
    return (bool(parts) and fnmatchcase(parts[0], pattern[0])
            and match_parts(parts[1:], pattern[1:]))


def compile_rules(rules) -> list[tuple[list[tuple[str, ...]], str]]:
    """Each rule's pattern, brace-expanded and split into components."""
    return [([tuple(p.split("/")) for p in expand_braces(pattern)], layer)
            for pattern, layer in rules]


COMPILED_RULES = compile_rules(RULES)


def layer_of(path: PurePosixPath) -> str:
    """The layer of a path relative to the root: that of the first rule that matches."""
    for patterns, layer in COMPILED_RULES:
        if any(match_parts(path.parts, pattern) for pattern in patterns):
            return layer
    return UNASSIGNED


def check_tables() -> None:
    """Catches a typo in the tables above before it silently weakens the check."""
    problems = [f"ALLOWED has no entry for layer {layer}" for layer in ALL - set(ALLOWED)]
    problems += [f"ALLOWED has an entry for unknown layer {layer}"
                 for layer in set(ALLOWED) - ALL]
    problems += [f"ALLOWED[{layer!r}] names unknown layers {sorted(set(allowed) - ALL)}"
                 for layer, allowed in ALLOWED.items() if not set(allowed) <= ALL]
    problems += [f"RULES maps {pattern} to unknown layer {layer}"
                 for pattern, layer in RULES if layer not in ALL]
    if problems:
        sys.exit("check_layers: bad tables:\n  " + "\n  ".join(problems))

# ---------------------------------------------------------------------------------------
# Reading includes.
# ---------------------------------------------------------------------------------------

# Comments, and the literals inside which '//' or '/*' starts no comment.
_COMMENT_OR_LITERAL = re.compile(r'''
      (?P<comment> //(?:\\\n|[^\n])* | /\*.*?\*/ )                 # line or block comment
    | \b(?:u8|u|U|L)?R"(?P<delim>[^()\\\s]{0,16})\(.*?\)(?P=delim)"  # raw string
    | "(?:\\.|[^"\\\n])*"                                          # string
    | (?<![0-9A-Za-z_])'(?:\\.|[^'\\\n])*'                         # char, not 1'000
''', re.DOTALL | re.VERBOSE)

_INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"([^"\n]+)"', re.MULTILINE)


def strip_comments(text: str) -> str:
    """The text with every comment blanked out, newlines kept so line numbers hold."""
    def blank(match: re.Match) -> str:
        if match.group("comment") is None:
            return match.group(0)
        return re.sub(r"[^\n]", " ", match.group(0))
    return _COMMENT_OR_LITERAL.sub(blank, text)


def quoted_includes(text: str) -> list[tuple[int, str]]:
    """(line number, spelled path) of every `#include "..."` outside comments."""
    code = strip_comments(text)
    return [(code.count("\n", 0, m.start()) + 1, m.group(1)) for m in _INCLUDE.finditer(code)]


def resolve(root: Path, includer: PurePosixPath, spelled: str) -> PurePosixPath | None:
    """The file of the tree an include names, relative to root, or None if outside it."""
    for base in (includer.parent.as_posix(), *INCLUDE_ROOTS):
        candidate = posixpath.normpath(posixpath.join(base, spelled))
        if candidate.startswith(("/", "../")) or candidate == "..":
            continue
        if (root / candidate).is_file():
            return PurePosixPath(candidate)
    return None

# ---------------------------------------------------------------------------------------
# The check.
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Violation:
    path: PurePosixPath
    line: int
    message: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}: {self.message}"


def source_files(root: Path) -> list[PurePosixPath]:
    """Every C++ source under SCAN_DIRS, relative to root, sorted."""
    files = []
    for scan_dir in SCAN_DIRS:
        for path in (root / scan_dir).rglob("*"):
            if path.suffix in SOURCE_SUFFIXES and path.is_file():
                files.append(PurePosixPath(path.relative_to(root).as_posix()))
    return sorted(files)


def read_text(path: Path) -> str:
    """The file's text; empty if it was moved away since it was listed."""
    try:
        return path.read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        return ""


def check_file(root: Path, path: PurePosixPath) -> list[Violation]:
    """The layering violations of one source file."""
    layer = layer_of(path)
    if layer == UNASSIGNED:
        return [Violation(path, 1, "no layer rule matches this file; add one to RULES "
                                   "in scripts/check_layers.py")]
    violations = []
    for line, spelled in quoted_includes(read_text(root / path)):
        included = resolve(root, path, spelled)
        if included is None:
            continue
        included_layer = layer_of(included)
        if included_layer not in ALLOWED[layer]:
            violations.append(Violation(
                path, line, f'{layer} may not include "{spelled}" '
                            f"({included}, layer {included_layer})"))
    return violations


def check_tree(root: Path) -> tuple[list[Violation], int]:
    """All violations under root, and the number of files checked."""
    files = source_files(root)
    return [v for path in files for v in check_file(root, path)], len(files)


def summary(violations: list[Violation], file_count: int) -> str:
    if not violations:
        return f"check_layers: no layering violation in {file_count} files"
    offenders = len({v.path for v in violations})
    return (f"check_layers: {len(violations)} layering violation(s) in {offenders} "
            f"of {file_count} files")


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--root", type=Path, default=Path(__file__).resolve().parent.parent,
                        help="the tree to check (default: this script's repository)")
    return parser.parse_args(argv)


def main(argv: list[str]) -> int:
    check_tables()
    args = parse_args(argv)
    if not args.root.is_dir():
        sys.exit(f"check_layers: no such directory: {args.root}")
    violations, file_count = check_tree(args.root)
    for violation in violations:
        print(violation)
    print(summary(violations, file_count))
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
