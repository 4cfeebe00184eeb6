"""Run the README's curl examples verbatim against a running aosd and check them.

    python3 .ci/readme_examples.py http://127.0.0.1:PORT [README.md]

Every ```sh block of the README that talks to localhost:8080 is run with bash in a
scratch directory, with the address replaced by the given one and two shell functions
in front of the commands of the same name: `curl` adds --fail-with-body (an HTTP error
fails the command) and `head` drains what it does not print (so the upstream curl or
python3 does not die of a closed pipe). A command that fails, or prints nothing and writes no file, fails the
check. Where the text after a block says what it "gives", each `"object": {"key":
number, ...}` group quoted there is compared with the reply of the block's last
command, to the digits quoted.

Blocks that start or build things (cargo, docker, kubectl) are left to the sections that
test those.
"""

import json
import os
import re
import subprocess
import sys
import tempfile

WRAPPERS = r"""
curl() { command curl --fail-with-body "$@"; }
head() { command head "$@"; cat >/dev/null; }
set -o pipefail
"""
# Seconds one README command may take (the slowest, a 174-candidate placement scan, takes
# well under one).
TIMEOUT = 120


def blocks(text):
    """(commands, the prose after the block up to the next blank line) per sh block."""
    out = []
    for m in re.finditer(r"```sh\n(.*?)```\n", text, re.S):
        after = text[m.end():].lstrip("\n").split("\n\n", 1)[0]
        out.append((m.group(1), after))
    return out


def scan(line, quote):
    """The line's code without its comment, and the quote (' or ") still open after it."""
    code = []
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1].isspace()):
            break
        code.append(ch)
    return "".join(code), quote


def commands(block):
    """The block's commands: lines joined across trailing backslashes and open quotes."""
    cmds, cur, quote = [], [], None
    for line in block.splitlines():
        code, quote = scan(line, quote)
        cur.append(line)
        if quote or code.rstrip().endswith("\\"):
            continue
        if "".join(cur).strip():
            cmds.append("\n".join(cur))
        cur = []
    if cur:
        cmds.append("\n".join(cur))
    return cmds


def quoted_figures(prose):
    """{object: {key: (value, decimals)}} from `"object": {"key": 469297, ...}` groups."""
    found = {}
    for obj, inner in re.findall(r'"(\w+)":\s*\{([^}]*)\}', prose):
        for key, num in re.findall(r'"(\w+)":\s*(-?\d+(?:\.\d+)?)', inner):
            decimals = len(num.split(".")[1]) if "." in num else 0
            found.setdefault(obj, {})[key] = (float(num), decimals)
    return found


def main():
    base = sys.argv[1].rstrip("/")
    readme = sys.argv[2] if len(sys.argv) > 2 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "README.md")
    with open(readme, encoding="utf-8") as f:
        text = f.read()
    ran = failed = 0
    for block, after in blocks(text):
        if "localhost:8080" not in block or re.search(r"^\s*(cargo|docker|kubectl)\b", block, re.M):
            continue
        said = quoted_figures(after) if re.search(r"\bgives\b", after) else {}
        runs = [c for c in commands(block) if "curl" in c]
        for n, cmd in enumerate(runs):
            # What the prose says the block gives is the last command's reply.
            figures = said if n == len(runs) - 1 else {}
            ran += 1
            live = cmd.replace("http://localhost:8080", base).replace("localhost:8080", base)
            with tempfile.TemporaryDirectory() as scratch:
                try:
                    proc = subprocess.run(["bash", "-c", WRAPPERS + live], cwd=scratch,
                                          capture_output=True, timeout=TIMEOUT)
                except subprocess.TimeoutExpired:
                    proc = None
                files = {n: os.path.getsize(os.path.join(scratch, n)) for n in os.listdir(scratch)}
            first = cmd.strip().splitlines()[-1].strip()[:90]
            problems = []
            if proc is None:
                problems.append(f"no answer within {TIMEOUT} s")
            elif proc.returncode != 0:
                problems.append(f"exit {proc.returncode}: {proc.stderr.decode(errors='replace')[-400:]}"
                                f" {proc.stdout.decode(errors='replace')[-400:]}")
            elif not proc.stdout.strip() and not any(files.values()):
                problems.append("no output and no file written")
            if not problems and figures:
                try:
                    reply = json.loads(proc.stdout)
                except ValueError as e:
                    problems.append(f"the block's reply is not JSON ({e})")
                else:
                    for obj, keys in figures.items():
                        for key, (want, decimals) in keys.items():
                            got = (reply.get(obj) or {}).get(key)
                            if not isinstance(got, (int, float)) or abs(got - want) > 0.5 * 10.0 ** -decimals + 1e-9:
                                problems.append(f'the README says "{obj}.{key}" is {want}, the reply has {got}')
            status = "ok" if not problems else "FAILED"
            extra = ", ".join(f"{n} {s} bytes" for n, s in files.items())
            print(f"---- README example {status}: ...{first}" + (f" ({extra})" if extra else "")
                  + (f" ({sum(len(k) for k in figures.values())} quoted figures)" if figures and not problems else ""))
            for p in problems:
                print(f"     {p}")
            failed += bool(problems)
    if ran == 0:
        sys.exit("no README example talks to localhost:8080: nothing checked")
    print(f"---- README examples: {ran - failed} of {ran} passed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
