"""A real JupyterHub on 127.0.0.1 for tests/test_hub.py and benchmarks/bench_hub_sizing.py.

JupyterHub (PyPI ``jupyterhub``) with its proxy (npm ``configurable-http-proxy``, from
tools/hubtools.py), the dummy authenticator, ``SimpleLocalProcessSpawner`` (one home per user
under the hub's folder, every user the same OS user) and this venv's ``jupyterhub-singleuser``
as the single-user server; a service token with admin scopes for the REST API. Started in a
process group of its own; :meth:`LocalHub.stop` stops the hub (which stops the servers and the
proxy) and then, by PID, anything of its process tree still running. Nothing happens on import.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

from browserkit import free_port, start_server, stop_pids, stop_server, wait_http

BIN = Path(sys.executable).parent              # the course venv's scripts (jupyterhub-singleuser)

HUB_CONFIG = """\
# written by tests/hubkit.py
import json
s = json.loads({settings!r})
c.JupyterHub.ip = "127.0.0.1"
c.JupyterHub.port = s["port"]
c.JupyterHub.hub_ip = "127.0.0.1"
c.JupyterHub.hub_port = s["hub_port"]
c.ConfigurableHTTPProxy.api_url = "http://127.0.0.1:%d" % s["proxy_api_port"]
c.ConfigurableHTTPProxy.command = [s["proxy"]]
c.ConfigurableHTTPProxy.pid_file = s["tmp"] + "/proxy.pid"
c.JupyterHub.db_url = "sqlite:///" + s["tmp"] + "/jupyterhub.sqlite"
c.JupyterHub.cookie_secret_file = s["tmp"] + "/cookie_secret"
c.JupyterHub.pid_file = s["tmp"] + "/hub.pid"
c.JupyterHub.authenticator_class = "dummy"
c.DummyAuthenticator.password = s["password"]
c.Authenticator.allow_all = True
c.JupyterHub.spawner_class = "simple"
c.SimpleLocalProcessSpawner.home_dir_template = s["tmp"] + "/home/{{username}}"
c.Spawner.ip = "127.0.0.1"
c.Spawner.cmd = [s["singleuser"]]
c.Spawner.args = s["args"]
c.Spawner.default_url = "/lab"
c.Spawner.environment = s["environment"]
c.Spawner.start_timeout = 90
c.Spawner.http_timeout = 90
c.JupyterHub.services = [{{"name": "ikcourse-test", "api_token": s["token"]}}]
c.JupyterHub.load_roles = [{{"name": "ikcourse-test", "services": ["ikcourse-test"],
                            "scopes": ["list:users", "admin:users", "read:servers", "admin:servers",
                                       "access:servers"]}}]
"""


def process_tree(pid: int) -> list[int]:
    """The PIDs of every descendant of ``pid`` (none if it is gone)."""
    import psutil
    try:
        return [p.pid for p in psutil.Process(pid).children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


class LocalHub:
    """A JupyterHub in ``tmp`` (``tmp/home/<user>`` are the homes), on free 127.0.0.1 ports."""

    def __init__(self, tmp: Path, proxy: Path, lab_args: list[str] | None = None):
        import matplotlib
        self.tmp, self.pids, self.proc = tmp, set(), None
        self.password, self.token = secrets.token_hex(8), secrets.token_hex(16)
        singleuser = shutil.which("jupyterhub-singleuser", path=str(BIN))
        root = os.name != "nt" and os.geteuid() == 0
        self.path = str(BIN) + os.pathsep + os.environ.get("PATH", "")
        self.settings = {
            "tmp": str(tmp), "port": free_port(), "hub_port": free_port(), "proxy_api_port": free_port(),
            "proxy": str(proxy), "password": self.password, "token": self.token, "singleuser": singleuser,
            "args": list(lab_args or []) + (["--allow-root"] if root else []),
            "environment": {"PATH": self.path,
                            "MPLCONFIGDIR": matplotlib.get_configdir(),   # its font cache is built already
                            "GIT_CONFIG_NOSYSTEM": "1"},
        }
        self.base = f"http://127.0.0.1:{self.settings['port']}"

    def home(self, user: str) -> Path:
        return self.tmp / "home" / user

    def start(self, timeout: float = 60) -> float:
        """Start the hub; returns the seconds until its API answered through the proxy."""
        config = self.tmp / "jupyterhub_config.py"
        config.write_text(HUB_CONFIG.format(settings=json.dumps(self.settings)), encoding="utf-8")
        self.proc = start_server([sys.executable, "-m", "jupyterhub", "-f", str(config)], self.tmp / "hub.log",
                                 cwd=self.tmp, env={**os.environ, "PATH": self.path})
        return wait_http(f"{self.base}/hub/api/", self.proc, "JupyterHub (through configurable-http-proxy)",
                         timeout=timeout)

    def api(self, path: str, method: str = "GET", data: dict | None = None):
        body = None if data is None else json.dumps(data).encode()
        req = urllib.request.Request(f"{self.base}/hub/api{path}", method=method, data=body,
                                     headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(req, timeout=10) as r:
            text = r.read()
        return json.loads(text) if text else None

    def spawn(self, user: str, timeout: float = 90) -> str:
        """Create ``user`` and start their server through the REST API; returns the server's URL."""
        try:
            self.api(f"/users/{user}", "POST")
        except urllib.error.HTTPError as exc:
            if exc.code != 409:                          # 409: exists already
                raise
        self.api(f"/users/{user}/server", "POST")
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            server = (self.api(f"/users/{user}").get("servers") or {}).get("")
            if server and server.get("ready"):
                self.remember()
                return self.base + server["url"]
            time.sleep(0.25)
        raise RuntimeError(f"the server of {user} was not ready within {timeout:.0f} s")

    def remember(self) -> None:
        """Note the PIDs now under the hub (proxy, servers, kernels), to stop them for sure at the end."""
        if self.proc is not None:
            self.pids.update(process_tree(self.proc.pid))

    def stop(self) -> list[int]:
        """Stop the hub (it stops servers and proxy), then any process it left, by PID; returns PIDs still alive."""
        import psutil
        if self.proc is None:
            return []
        self.remember()
        try:
            stop_server(self.proc, timeout=30)
        finally:
            stop_pids(self.pids)
        return [p for p in self.pids if psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE]
