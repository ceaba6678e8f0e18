#!/usr/bin/env python3
"""Writes out the curriculum-test sampling that nav2 runs made before issue 26 used.

Until issue 26, a nav2 run that left `test.tasks_per_level` unset sampled 24 tasks from each
level (what `test.sampling = "per_level"` now names); since, the default draws the sample from
all tested levels' tasks alike ("pooled"). Configs written before then do not say which, so
read by the new code they would claim the new protocol. This adds `"sampling": "per_level"`
to the `test` object of every nav2 config.json and sweep-config.json under the folders given
(docs/results/runs by default), as text, so nothing else in the files changes. Runs of nav1
and the arm test every task, where the two samplings are the same; they are left alone.
Running it again changes nothing.

Usage (from the repository root): python3 docs/results/mark-per-level-tests.py [FOLDER ...]
"""

import json
import pathlib
import re
import sys

TEST_END = re.compile(r'("tasks_per_level": (?:null|\d+))(\n\s*\})')


def mark(path: pathlib.Path) -> bool:
    text = path.read_text()
    config = json.loads(text)
    if config.get("scenario") != "nav2" or "sampling" in config.get("test", {}):
        return False
    marked, count = TEST_END.subn(r'\1,\n    "sampling": "per_level"\2', text)
    if count != 1:
        raise SystemExit(f"{path}: expected one test object ending in tasks_per_level")
    if json.loads(marked)["test"]["sampling"] != "per_level":
        raise SystemExit(f"{path}: the edit did not land in the test object")
    path.write_text(marked)
    return True


def main() -> None:
    folders = [pathlib.Path(f) for f in sys.argv[1:]] or [pathlib.Path("docs/results/runs")]
    changed = 0
    for folder in folders:
        for name in ("config.json", "sweep-config.json"):
            for path in sorted(folder.rglob(name)):
                changed += mark(path)
    print(f"marked {changed} files")


if __name__ == "__main__":
    main()
