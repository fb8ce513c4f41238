#!/usr/bin/env python3
"""Turns CMake's --graphviz output into the module graph of docs/ARCHITECTURE.md.

Keeps the project's libraries (polibot_*) and the stack's process executables, drops the test
executables, the system libraries and the thin third-party wrappers (polibot_opencv, ...), and
groups the targets by the folder whose CMakeLists.txt defines them (onboard/planner, sim, ...),
nested in their top-level folder (onboard, firmware, sim, tools, lcmtypes). Edge styles are
CMake's: solid = PUBLIC, dotted = PRIVATE, dashed = INTERFACE.

  module_graph_filter.py SOURCE_DIR IN.dot OUT.dot
"""
import collections
import pathlib
import re
import sys

KEEP = re.compile(r"^(polibot_\w+|polibot-(proprio|odometry|suspension|planner|sim))$")
DROP = re.compile(r"^polibot_(opencv|ompl|plan_ompl|liblinear)$")  # wrappers of third-party libs
TOP_COLOURS = {"onboard": "#e8f0fe", "firmware": "#fdf2e0", "sim": "#e6f4ea", "tools": "#f3e8fd",
               "lcmtypes": "#fce8e6"}


def target_dirs(root):
    """{target name: folder of the CMakeLists.txt that defines it, relative to root}."""
    out = {}
    pat = re.compile(r"add_(?:library|executable)\s*\(\s*([\w.+-]+)")
    for cml in sorted(root.rglob("CMakeLists.txt")):
        rel = cml.parent.relative_to(root)
        if rel.parts and (rel.parts[0].startswith("build") or rel.parts[0] in ("tests", "docs")):
            continue  # build trees, test executables, the install example
        for m in pat.finditer(cml.read_text(errors="replace")):
            out.setdefault(m.group(1), str(rel) if str(rel) != "." else "(top level)")
    return out


def main():
    root, src, dst = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    text = src.read_text()
    nodes = {}  # node id -> (label, shape)
    for m in re.finditer(r'^\s*"(node\d+)"\s*\[\s*label\s*=\s*"([^"]*)",\s*shape\s*=\s*(\w+)', text, re.M):
        nodes[m.group(1)] = (m.group(2), m.group(3))
    keep = {n for n, (label, _) in nodes.items() if KEEP.match(label) and not DROP.match(label)}
    edges = []
    for m in re.finditer(r'^\s*"(node\d+)"\s*->\s*"(node\d+)"\s*(\[[^\]]*\])?', text, re.M):
        a, b, attrs = m.group(1), m.group(2), m.group(3) or ""
        if a in keep and b in keep and a != b:
            style = re.search(r"style\s*=\s*(\w+)", attrs)
            edges.append((a, b, style.group(1) if style else "solid"))
    if not keep:
        sys.exit(f"{src}: no polibot_* target found")
    dirs = target_dirs(root)
    groups = collections.defaultdict(lambda: collections.defaultdict(list))
    for n in sorted(keep, key=lambda n: nodes[n][0]):
        label = nodes[n][0]
        d = dirs.get(label, "(generated)")
        top = d.split("/")[0]
        groups[top][d].append(n)

    out = ['digraph "polibot_modules" {',
           '  graph [rankdir=TB, fontname="Helvetica", fontsize=16, nodesep=0.25, ranksep=0.6, ratio=0.6,',
           '         label="Polibot module graph: CMake targets (polibot_* libraries, stack processes)\\n'
           'edge A -> B: A links B (solid PUBLIC, dotted PRIVATE, dashed INTERFACE; transitive edges removed)",',
           '         labelloc=t];',
           '  node [fontname="Helvetica", fontsize=12, style=filled, fillcolor=white];',
           '  edge [color="#555555", arrowsize=0.6];']
    for top in sorted(groups):
        out.append(f'  subgraph "cluster_{top}" {{')
        out.append(f'    label="{top}/"; style="rounded,filled"; fillcolor="{TOP_COLOURS.get(top, "#eeeeee")}"; '
                   'color="#999999"; fontsize=14;')
        for d in sorted(groups[top]):
            members = groups[top][d]
            nested = d != top
            if nested:
                out.append(f'    subgraph "cluster_{d}" {{ label="{d}"; style="rounded"; color="#777777"; fontsize=12;')
            for n in members:
                label, shape = nodes[n]
                shape = "box" if shape == "egg" else ("component" if shape == "pentagon" else "ellipse")
                extra = ', fillcolor="#ffe9a8", style="filled,bold"' if shape == "box" else ""
                out.append(f'      "{label}" [shape={shape}{extra}];')
            if nested:
                out.append("    }")
        out.append("  }")
    for a, b, style in sorted(set(edges)):
        out.append(f'  "{nodes[a][0]}" -> "{nodes[b][0]}" [style={style}];')
    out.append("}")
    dst.write_text("\n".join(out) + "\n")
    print(f"{dst}: {len(keep)} targets, {len(set(edges))} edges before transitive reduction")


if __name__ == "__main__":
    main()
