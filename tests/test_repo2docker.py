"""BinderHub and repo2docker-built hub images install the course as pinned, and open notebook 01.

repo2docker (PyPI ``jupyter-repo2docker``, a test dependency pinned in tools/test-requirements.txt)
prints the Dockerfile it would build with ``--no-build --debug --no-run``; no Docker is needed.
On a clean copy of this working tree (no .venv, no build/) the test asserts that the image

* is built on the Python of ``binder/runtime.txt`` (repo2docker's conda environment for it);
* copies the repository and then installs ``binder/requirements.txt``, which is nothing but
  ``-r ../environment.txt`` (the one list of pins) and ``.`` (the course package), and no other
  ``pip install``;
* runs ``binder/postBuild`` last, which makes every server of the image open notebook 01: tested
  by running postBuild into a temporary prefix and asking a real ``jupyter notebook`` and
  ``jupyter lab`` (the commands BinderHub and ``jupyter lab`` users start) where ``/`` leads.
"""

from __future__ import annotations

import http.client
import importlib.util
import json
import os
import re
import secrets
import subprocess
import sys
from pathlib import Path

import pytest

import nbtools
from browserkit import copy_working_tree, free_port, start_server, stop_server, wait_http

pytestmark = pytest.mark.once      # starts servers / runs repo2docker: main pass only

ROOT = nbtools.ROOT
BINDER = ROOT / "binder"
SUPPORTED = ("3.11", "3.12", "3.13")
FIRST = "notebooks/01_two_worlds.ipynb"


def pin_names(text: str) -> set[str]:
    return {re.split(r"==", ln.strip())[0].lower() for ln in text.splitlines() if ln.strip() and not ln.startswith("#")}


def requirement_lines(path: Path) -> list[str]:
    return [ln.split("#", 1)[0].strip() for ln in path.read_text(encoding="utf-8").splitlines()
            if ln.split("#", 1)[0].strip()]


@pytest.fixture(scope="module")
def copy(tmp_path_factory) -> Path:
    return copy_working_tree(ROOT, tmp_path_factory.mktemp("r2d") / "ikcourse")


@pytest.fixture(scope="module")
def dockerfile(copy) -> tuple[str, str]:
    """(the Dockerfile repo2docker prints for the clean copy, everything it printed)."""
    if importlib.util.find_spec("repo2docker") is None:
        pytest.fail("jupyter-repo2docker is not installed in the course venv: "
                    f"{Path(sys.executable).name} -m pip install -r tools/test-requirements.txt "
                    "(tools/course.py test does it)")
    proc = subprocess.run([sys.executable, "-m", "repo2docker", "--no-build", "--debug", "--no-run", str(copy)],
                          cwd=copy, capture_output=True, text=True, timeout=180)
    out = proc.stdout + "\n" + proc.stderr
    assert proc.returncode == 0, f"repo2docker failed ({proc.returncode}):\n{out[-3000:]}"
    start = out.find("FROM ")
    assert start >= 0, f"repo2docker printed no Dockerfile:\n{out[-3000:]}"
    # repo2docker names the build files it copies with escapism ('-' + two hex digits per special character)
    text = re.sub(r"build_script_files/\S+", lambda f: re.sub(r"-([0-9a-f]{2})", lambda m: chr(int(m.group(1), 16)),
                                                              f.group(0)), out[start:])
    return text, out


def test_binder_files_keep_one_list_of_pins(copy):
    assert (copy / "binder").is_dir() and not (copy / ".binder").exists(), "repo2docker reads binder/ (only one of them)"
    lines = requirement_lines(copy / "binder" / "requirements.txt")
    assert lines == ["-r ../environment.txt", "."], \
        f"binder/requirements.txt must hold only environment.txt (by reference) and the package: {lines}"
    # pip reads a -r path relative to the file that names it, a local path relative to the working
    # directory (repo2docker's: the repository)
    assert (copy / "binder" / "../environment.txt").resolve() == (copy / "environment.txt").resolve()
    assert (copy / "environment.txt").read_text() == (ROOT / "environment.txt").read_text()
    assert {"jupyterhub", "nbgitpuller", "notebook", "jupyterlab", "jupyterlab-slideshow", "ipympl"} \
        <= pin_names((ROOT / "environment.txt").read_text()), "the hub's single-user environment needs these pins"
    # the test tools are not the course's: none of them in environment.txt
    assert not pin_names((ROOT / "tools" / "test-requirements.txt").read_text()) & pin_names((ROOT / "environment.txt").read_text())


def runtime_version() -> str:
    m = re.fullmatch(r"python-(3\.\d+)\s*", (BINDER / "runtime.txt").read_text())
    assert m, f"binder/runtime.txt must read python-3.X: {(BINDER / 'runtime.txt').read_text()!r}"
    assert m.group(1) in SUPPORTED, f"binder/runtime.txt asks for Python {m.group(1)}; supported: {SUPPORTED}"
    return m.group(1)


def test_repo2docker_installs_environment_txt_and_the_package_on_the_pinned_python(dockerfile):
    text, out = dockerfile
    version = runtime_version()
    assert f"Building conda environment for python={version}" in out, out[:2000]
    assert "Python version unspecified" not in out
    assert re.search(rf"environment\.py-{re.escape(version)}-linux-64\.lock", text), \
        f"the image's conda environment is not the Python {version} one"
    lines = [ln.strip() for ln in text.splitlines()]
    copy_all = [i for i, ln in enumerate(lines) if re.fullmatch(r"COPY --chown=\S+ src/ \$\{REPO_DIR\}/", ln)]
    pip = [i for i, ln in enumerate(lines) if "pip install" in ln]
    post = [i for i, ln in enumerate(lines) if ln == "RUN ./binder/postBuild"]
    assert len(copy_all) == 1 and len(post) == 1, "\n".join(lines)
    assert [lines[i] for i in pip] == ['RUN ${KERNEL_PYTHON_PREFIX}/bin/pip install --no-cache-dir -r "binder/requirements.txt"'], \
        "the image must pip-install binder/requirements.txt and nothing else:\n" + "\n".join(lines[i] for i in pip)
    assert copy_all[0] < pip[0] < post[0], "the repository must be copied before the install (-r ../environment.txt, .)"


@pytest.mark.parametrize("app", ["notebook", "jupyterlab"])
def test_postbuild_makes_the_servers_open_notebook_01(app, copy, tmp_path):
    prefix = tmp_path / "prefix"
    config = prefix / "etc" / "jupyter" / "jupyter_server_config.json"
    config.parent.mkdir(parents=True)
    config.write_text(json.dumps({"MappingKernelManager": {"cull_idle_timeout": 3600}}))   # merged, not replaced
    env = {**os.environ, "NB_PYTHON_PREFIX": str(prefix)}
    for _ in range(2):                                   # idempotent
        proc = subprocess.run([sys.executable, str(copy / "binder" / "postBuild")], env=env,
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 0, proc.stderr
    settings = json.loads(config.read_text())
    assert settings["MappingKernelManager"] == {"cull_idle_timeout": 3600}
    assert (copy / FIRST).is_file()
    port, token = free_port(), secrets.token_hex(8)
    server_env = {**os.environ, "JUPYTER_CONFIG_PATH": str(config.parent), "JUPYTER_CONFIG_DIR": str(tmp_path / "cfg"),
                  "JUPYTER_DATA_DIR": str(tmp_path / "data"), "JUPYTER_RUNTIME_DIR": str(tmp_path / "runtime")}
    server = start_server([sys.executable, "-m", app, "--no-browser", "--allow-root", "--ip=127.0.0.1",
                           f"--port={port}", "--port-retries=0", f"--ServerApp.token={token}",
                           f"--ServerApp.root_dir={copy}"], tmp_path / "server.log", cwd=copy, env=server_env)
    try:
        wait_http(f"http://127.0.0.1:{port}/api/status?token={token}", server, f"jupyter {app}", timeout=60)
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        conn.request("GET", f"/?token={token}")
        r = conn.getresponse()
        location = r.getheader("Location") or ""
        conn.close()
    finally:
        stop_server(server)
    assert r.status in (301, 302) and location.split("?")[0].endswith(f"/lab/tree/{FIRST}"), \
        f"jupyter {app} with the image's config sends / to {r.status} {location!r}, not notebook 01"
