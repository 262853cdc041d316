"""Which flexair computed a folder's results, so a resumed run never mixes two versions.

A resumable run (``flexair reproduce``'s ``jobs.jsonl``, a sweep's ``results.csv``) keys its
finished jobs by what they compute, not by the code that computed them. Started again after the
package (or one of its built-in robot and design files) changed, it would silently keep the old
rows beside new ones. So the folder records the source it was started with, in
``SOURCE_NAME``, and refuses to continue under another.

The fingerprint is a digest of every file of the installed ``flexair`` package (code and the
built-in robot, design and mapping files), so any edit counts; robot files given by path are
digested by the jobs that read them (their rows carry their settings).
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from pathlib import Path

from flexair import __version__
from flexair.errors import FlexairError

SOURCE_NAME = ".flexair-source.json"
_PACKAGE = Path(__file__).resolve().parent
_SUFFIXES = (".py", ".toml", ".json", ".yaml", ".csv")


@lru_cache(maxsize=1)
def source_fingerprint() -> str:
    """sha256 over the package's files (relative path and bytes, in sorted order)."""
    digest = hashlib.sha256()
    files = sorted(p for p in _PACKAGE.rglob("*")
                   if p.suffix in _SUFFIXES and "__pycache__" not in p.parts and p.is_file())
    for path in files:
        digest.update(path.relative_to(_PACKAGE).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def source() -> dict[str, str]:
    """This process's flexair: its version and source fingerprint (for results files)."""
    return {"flexair": __version__, "source_sha256": source_fingerprint()}


def claim(folder: Path, *, has_results: bool, what: str) -> None:
    """Record this source in ``folder``, or refuse if the folder's results came from another.

    ``has_results``: the folder already holds finished rows (an earlier start of the run). Rows
    with no recorded source were written before flexair recorded it, so they are refused too.
    """
    marker = folder / SOURCE_NAME
    mine = source()
    if marker.is_file():
        try:
            theirs = json.loads(marker.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError):
            theirs = {}
        if theirs.get("source_sha256") != mine["source_sha256"]:
            raise FlexairError(
                f"{folder}: its {what} were computed by another flexair (source "
                f"{str(theirs.get('source_sha256', '?'))[:12]}, this one "
                f"{mine['source_sha256'][:12]}); resuming would mix the two: use --overwrite "
                "or another --out")
        return
    if has_results:
        raise FlexairError(f"{folder}: its {what} were computed by a flexair that did not "
                           "record its source; resuming could mix two versions: use "
                           "--overwrite or another --out")
    folder.mkdir(parents=True, exist_ok=True)
    marker.write_text(json.dumps(mine, indent=2) + "\n", encoding="utf-8")
