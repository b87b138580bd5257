"""Do the pins install from wheels on every supported Python and platform? (asks PyPI, installs nothing)

Usage (any Python with pip)::

    python tools/wheels.py            # check environment.txt, print the table
    python tools/wheels.py --write    # ... and store it in tools/wheels-report.txt

The check takes a few minutes (pip's resolver, 16 targets), too long for every test run, so
its table is stored with the hash of the file it checked; ``tests/test_repository.py`` fails
when environment.txt changes and the report was not written again.

For each supported Python (3.11-3.14) and each platform students
use (Windows x64, macOS on Apple silicon and on Intel, Linux x86_64), pip resolves the
requirements with ``--only-binary=:all:`` for that target (``pip install --dry-run
--report``: only metadata is downloaded), so a pin whose release or a dependency of it has no
wheel there is found without that machine. Prints one line per target; exit status 1 if a
target fails.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REQUIREMENTS = ROOT / "environment.txt"
REPORT = ROOT / "tools" / "wheels-report.txt"
#: the course supports these (tools/courselib.py SUPPORTED); 3.14 is supported on the strength of this check
PYTHONS = ("3.11", "3.12", "3.13", "3.14")
#: target name -> pip --platform tags (pip takes several; a wheel matching any of them counts)
PLATFORMS = {
    "Windows x64": ["win_amd64"],
    # 12+: scipy's arm64 wheels start at macOS 12 (every Apple-silicon Mac runs 12 or later)
    "macOS arm64 (12+)": ["macosx_12_0_arm64", "macosx_11_0_arm64"],
    "macOS x86_64 (12+)": [f"macosx_{v}_x86_64" for v in ("12_0", "11_0", "10_15", "10_13", "10_9")],
    "Linux x86_64 (glibc 2.28+)": ["manylinux_2_28_x86_64", "manylinux_2_27_x86_64", "manylinux_2_17_x86_64",
                                   "manylinux2014_x86_64", "manylinux_2_12_x86_64", "manylinux2010_x86_64",
                                   "manylinux_2_5_x86_64", "manylinux1_x86_64"],
}


def resolve(requirements: list[Path], python: str, tags: list[str]) -> tuple[bool, str]:
    """Resolve ``requirements`` for one target; (ok, summary line)."""
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "report.json"
        cmd = [sys.executable, "-m", "pip", "install", "--dry-run", "--ignore-installed", "--quiet",
               "--disable-pip-version-check", "--only-binary=:all:", "--python-version", python,
               "--target", str(Path(tmp) / "t"), "--report", str(report)]
        for tag in tags:
            cmd += ["--platform", tag]
        for req in requirements:
            cmd += ["-r", str(req)]
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        except subprocess.TimeoutExpired:
            return False, "pip timed out after 600 s"
        if proc.returncode != 0:
            errors = [ln for ln in (proc.stdout + proc.stderr).splitlines() if ln.startswith("ERROR")]
            return False, (errors or ["pip failed"])[-1]
        installs = json.loads(report.read_text())["install"]
        not_wheels = [i["metadata"]["name"] for i in installs
                      if not i["download_info"]["url"].endswith(".whl")]
        if not_wheels:
            return False, f"not wheels: {', '.join(not_wheels)}"
        pure = sum(i["download_info"]["url"].endswith("-none-any.whl") for i in installs)
        return True, f"{len(installs)} wheels ({pure} pure Python)"


def requirements_hash(path: Path = REQUIREMENTS) -> str:
    """sha256 of the pins' lines (comments and blank lines do not count)."""
    lines = [ln.strip() for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    return hashlib.sha256("\n".join(lines).encode()).hexdigest()


def main(argv: list[str]) -> int:
    write = "--write" in argv
    requirements = [REQUIREMENTS]
    targets = [(py, name) for py in PYTHONS for name in PLATFORMS]
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda t: resolve(requirements, t[0], PLATFORMS[t[1]]), targets))
    failed = 0
    lines = [f"# tools/wheels.py --write: environment.txt sha256 {requirements_hash()}"]
    for (py, name), (ok, summary) in zip(targets, results):
        failed += not ok
        mark = "ok  " if ok else "FAIL"
        lines.append(f"{mark} Python {py} {name:28s} {summary}")
    lines.append(f"{len(targets) - failed} of {len(targets)} targets resolve from wheels")
    print("\n".join(lines))
    if write:
        REPORT.write_text("\n".join(lines) + "\n")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
