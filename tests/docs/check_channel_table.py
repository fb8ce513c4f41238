#!/usr/bin/env python3
"""Fails when the top-level README's LCM channel table and the code disagree (issue 17).

What the code says, read from the sources (no build needed):
  * the channel set and each channel's type: onboard/msgs/include/polibot/msgs/channels.hpp
    (`constexpr const char* kName = "CHANNEL";  // type_t`);
  * the stack's processes: `polibot-<m>` of every onboard/<m> whose main calls `run_node_main`
    (a core::Node run by the node runner), and `polibot-sim`;
  * what a process publishes: the channel constants passed first to a `publish...(` call in its
    module's sources (`out.lcm.publish(msgs::kTerrain, m)`, `publish_path(kChLocal, ...)`;
    module-local aliases `constexpr const char* kChX = msgs::kY;` are resolved);
  * what it reads: the list its Node returns from `lcm_channels()`, and `lcm_subscribe(lcm, CH, ...)`;
  * the node runner (onboard/core) adds its own to every node process: it publishes
    POLIBOT_HEALTH and, with `--clock sim`, reads POLIBOT_CLOCK.

What the README says: the table under "## LCM channels", columns `channel`, `type`,
`published by`, `read by`. A channel cell may name several channels (each in backticks); in the
process cells the `polibot-*` names outside parentheses are the claim, text in parentheses is
commentary (tools such as the demo monitor, flags, rates) and is not checked.

Each disagreement is printed on its own line naming the channel; exit status 1 when there is any.
`--self-test` also checks that the check catches a removed row, an extra row, a wrong type and a
wrong publisher / reader (on mutated copies of the README).
"""
import argparse
import pathlib
import re
import sys
import tempfile

CHANNELS_HPP = "onboard/msgs/include/polibot/msgs/channels.hpp"
README = "README.md"
SECTION = "## LCM channels"
SOURCE_SUFFIXES = (".cpp", ".hpp", ".h", ".cc")


class CheckError(Exception):
    """The code could not be read the way this check expects (a refactor it does not know)."""


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def read_channels(root):
    """{constant name: (channel string, type)} from channels.hpp."""
    path = root / CHANNELS_HPP
    consts = {}
    pat = re.compile(r'constexpr\s+const\s+char\s*\*\s*(k\w+)\s*=\s*"([A-Z0-9_]+)"\s*;\s*(?://\s*(\w+))?')
    for m in pat.finditer(path.read_text()):
        consts[m.group(1)] = (m.group(2), m.group(3) or "")
    if not consts:
        raise CheckError(f"{CHANNELS_HPP}: no channel constants found")
    untyped = [c for c, (_, t) in consts.items() if not t]
    if untyped:
        raise CheckError(f"{CHANNELS_HPP}: no '// type_t' comment after {', '.join(untyped)}")
    return consts


def sources(dirs):
    for d in dirs:
        if d.is_file():
            yield d
            continue
        for p in sorted(d.rglob("*")):
            if p.suffix in SOURCE_SUFFIXES and p.is_file():
                yield p


class ModuleCode:
    """Channel constants a module publishes and reads, derived from its sources."""

    def __init__(self, root, dirs, consts):
        self.texts = {p.relative_to(root): strip_comments(p.read_text(errors="replace"))
                      for p in sources(dirs)}
        self.consts = consts
        self.aliases = {}
        alias_pat = re.compile(
            r"constexpr\s+const\s+char\s*\*\s*(\w+)\s*=\s*(?:(?:::)?polibot::)?msgs::(k\w+)\s*;")
        for text in self.texts.values():
            for m in alias_pat.finditer(text):
                self.aliases[m.group(1)] = m.group(2)

    def resolve(self, token, where):
        """Channel string of a token (msgs::kX, polibot::msgs::kX, an alias), None if the token
        is not a channel constant (a variable such as `ch` or `channel`)."""
        name = token.split("::")[-1]
        if "msgs::" in token or name in self.aliases or name in self.consts:
            name = self.aliases.get(name, name)
            if name not in self.consts:
                raise CheckError(f"{where}: '{token}' is not a constant of {CHANNELS_HPP}")
            return self.consts[name][0]
        if re.fullmatch(r"k[A-Z]\w*", name):
            raise CheckError(f"{where}: '{token}' looks like a channel constant but is neither in "
                             f"{CHANNELS_HPP} nor an alias of one")
        return None

    def published(self):
        out = set()
        for path, text in self.texts.items():
            for m in re.finditer(r"\bpublish\w*\s*\(\s*([\w:]+)\s*,", text):
                ch = self.resolve(m.group(1), path)
                if ch:
                    out.add(ch)
        return out

    def read(self):
        out = set()
        for path, text in self.texts.items():
            for m in re.finditer(r"\blcm_channels\s*\(\s*\)\s*const\s*(?:override\s*)?(?:final\s*)?"
                                 r"\{\s*return\s*\{([^}]*)\}", text):
                for tok in filter(None, (t.strip() for t in m.group(1).split(","))):
                    ch = self.resolve(tok, path)
                    if ch is None:
                        raise CheckError(f"{path}: lcm_channels() returns '{tok}', not a channel "
                                         "constant")
                    out.add(ch)
            for m in re.finditer(r"\blcm_subscribe\s*\(\s*[^,]+,\s*([\w:]+)", text):
                ch = self.resolve(m.group(1), path)
                if ch:
                    out.add(ch)
        return out


def node_processes(root):
    """[(process name, module dir)] of the onboard modules whose main runs a core::Node."""
    out = []
    for cml in sorted((root / "onboard").glob("*/CMakeLists.txt")):
        mod = cml.parent
        for m in re.finditer(r"add_executable\s*\(\s*(polibot-[\w-]+)\s+([^)\s]+)", cml.read_text()):
            main = mod / m.group(2)
            if main.is_file() and "run_node_main" in main.read_text():
                out.append((m.group(1), mod))
    if not out:
        raise CheckError("no onboard process found (add_executable(polibot-X src/..._main.cpp) "
                         "calling run_node_main)")
    return out


def code_table(root):
    """{channel: (type, publishers, readers)} as the code has it, and the process names."""
    consts = read_channels(root)
    pubs = {ch: set() for ch, _ in consts.values()}
    subs = {ch: set() for ch, _ in consts.values()}
    runner = ModuleCode(root, [root / "onboard/core"], consts)
    runner_pub, runner_read = runner.published(), runner.read()
    if not runner_pub:
        raise CheckError("onboard/core: the node runner publishes no channel constant")
    procs = [(name, ModuleCode(root, [mod / "src", mod / "include"], consts), True)
             for name, mod in node_processes(root)]
    procs.append(("polibot-sim", ModuleCode(root, [root / "sim/src", root / "sim/include"], consts),
                  False))
    for name, code, is_node in procs:
        p, r = code.published(), code.read()
        if is_node:
            p, r = p | runner_pub, r | runner_read
        if not (p - runner_pub):
            raise CheckError(f"{name}: no published channel found in its sources")
        for ch in p:
            pubs[ch].add(name)
        for ch in r:
            subs[ch].add(name)
    table = {ch: (t, pubs[ch], subs[ch]) for ch, t in consts.values()}
    return table, sorted(n for n, _, _ in procs)


def strip_parens(cell):
    prev = None
    while prev != cell:
        prev, cell = cell, re.sub(r"\([^()]*\)", " ", cell)
    return cell


def readme_table(text):
    """{channel: (type, publishers, readers)} from the README's channel table."""
    start = text.find("\n" + SECTION + "\n")
    if start < 0:
        raise CheckError(f"{README}: no '{SECTION}' section")
    body = text[start + len(SECTION) + 2:]
    end = body.find("\n## ")
    body = body if end < 0 else body[:end]
    rows = [ln.strip() for ln in body.splitlines() if ln.strip().startswith("|")]
    if len(rows) < 3:
        raise CheckError(f"{README}: no table under '{SECTION}'")

    def cells(row):
        return [c.strip() for c in row.strip("|").split("|")]

    header = [c.lower() for c in cells(rows[0])]
    need = ["channel", "type", "published by", "read by"]
    missing = [c for c in need if c not in header]
    if missing:
        raise CheckError(f"{README}: the channel table has no column {', '.join(missing)} "
                         f"(has: {', '.join(header)})")
    col = {c: header.index(c) for c in need}
    out = {}
    for row in rows[2:]:
        c = cells(row)
        if len(c) != len(header):
            raise CheckError(f"{README}: channel table row has {len(c)} cells, header {len(header)}: {row}")
        types = re.findall(r"`(\w+)`", c[col["type"]])
        pubs = set(re.findall(r"polibot-[a-z][\w-]*", strip_parens(c[col["published by"]])))
        reads = set(re.findall(r"polibot-[a-z][\w-]*", strip_parens(c[col["read by"]])))
        chans = re.findall(r"`([A-Z0-9_]+)`", c[col["channel"]])
        if not chans:
            raise CheckError(f"{README}: channel table row without a `CHANNEL`: {row}")
        for ch in chans:
            if ch in out:
                raise CheckError(f"{README}: {ch} has two rows in the channel table")
            out[ch] = (types[0] if len(types) == 1 else " ".join(types), pubs, reads)
    return out


def fmt(s):
    return ", ".join(sorted(s)) or "none"


def compare(code, doc):
    problems = []
    for ch in sorted(set(code) - set(doc)):
        problems.append(f"{ch}: in {CHANNELS_HPP}, missing from the {README} channel table")
    for ch in sorted(set(doc) - set(code)):
        problems.append(f"{ch}: in the {README} channel table, not a channel of {CHANNELS_HPP}")
    for ch in sorted(set(code) & set(doc)):
        (ct, cp, cr), (dt, dp, dr) = code[ch], doc[ch]
        if ct != dt:
            problems.append(f"{ch}: type `{dt}` in {README}, `{ct}` in {CHANNELS_HPP}")
        if cp != dp:
            problems.append(f"{ch}: published by {fmt(dp)} in {README}, by {fmt(cp)} in the code")
        if cr != dr:
            problems.append(f"{ch}: read by {fmt(dr)} in {README}, by {fmt(cr)} in the code")
    return problems


def self_test(readme_text, code):
    """The check must notice each kind of drift on a mutated copy of the README."""
    lines = readme_text.splitlines()
    sec = lines.index(SECTION)
    header = next(i for i in range(sec, len(lines)) if lines[i].startswith("|"))
    row = header + 2  # the first channel row
    names = [c.strip().lower() for c in lines[header].strip().strip("|").split("|")]
    col = {n: names.index(n) + 1 for n in ("type", "published by", "read by")}  # +1: leading "|"
    first = lines[row]
    ch = re.search(r"`([A-Z0-9_]+)`", first).group(1)
    failures = []

    def with_row(new_rows):
        return "\n".join(lines[:row] + new_rows + lines[row + 1:])

    def with_cell(name, value):
        cells = first.split("|")
        cells[col[name]] = value(cells[col[name]])
        return with_row(["|".join(cells)])

    def expect(what, mutated, needle):
        problems = compare(code, readme_table(mutated))
        if not any(needle in p for p in problems):
            failures.append(f"self-test '{what}': expected a problem mentioning '{needle}', got "
                            f"{problems or 'none'}")

    expect("row removed", with_row([]), f"{ch}: in {CHANNELS_HPP}")
    expect("row added", with_row([first, first.replace(f"`{ch}`", "`POLIBOT_NOT_IN_CODE`", 1)]),
           "POLIBOT_NOT_IN_CODE")
    expect("wrong type", with_cell("type", lambda c: " `wrong_t` "), "wrong_t")
    expect("wrong publisher", with_cell("published by", lambda c: c + " polibot-nobody"),
           "polibot-nobody")
    expect("publisher only in parentheses", with_cell("published by", lambda c: f" ({c.strip()}) "),
           f"{ch}: published by none")
    if code[ch][2]:
        expect("reader removed", with_cell("read by", lambda c: " (nothing) "), f"{ch}: read by none")
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--source-dir", default=str(pathlib.Path(__file__).resolve().parents[2]))
    ap.add_argument("--readme", help="README to check (default: SOURCE_DIR/README.md)")
    ap.add_argument("--self-test", action="store_true")
    ap.add_argument("--print-code", action="store_true",
                    help="print the table as the code has it (to write the README table)")
    a = ap.parse_args()
    root = pathlib.Path(a.source_dir)
    try:
        code, procs = code_table(root)
        if a.print_code:
            print("| channel | type | published by | read by |")
            print("|---|---|---|---|")
            for ch, (t, p, r) in code.items():
                print(f"| `{ch}` | `{t}` | {fmt(p)} | {fmt(r)} |")
            return 0
        readme = (pathlib.Path(a.readme) if a.readme else root / README).read_text()
        problems = compare(code, readme_table(readme))
        if a.self_test:
            problems += self_test(readme, code)
    except CheckError as e:
        print(f"check_channel_table: cannot check: {e}", file=sys.stderr)
        return 2
    for p in problems:
        print(p)
    if problems:
        print(f"check_channel_table: {len(problems)} disagreement(s) between {README} and the code "
              f"(the code's table: {sys.argv[0]} --print-code)", file=sys.stderr)
        return 1
    print(f"check_channel_table: {len(code)} channels, processes {', '.join(procs)}: README table "
          "matches the code" + (" (self-test passed)" if a.self_test else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
