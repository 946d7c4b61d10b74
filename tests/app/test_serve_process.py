"""``etiquette serve`` as a real process: migrations, the nav loop (in its child process),
a trial; killed with SIGKILL mid-trial (the child dies with it), then restarted: what was
written is kept and the trial is aborted.
A SIGTERM shuts down cleanly and ends the running trial as aborted too."""

from __future__ import annotations

import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.app.conftest import AUTH, TOKEN, wait_for


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie waiting to be reaped does not count)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False
    return state != "Z"


class Server:
    def __init__(self, data_dir: Path) -> None:
        self.port = free_port()
        env = {
            **os.environ,
            "ETIQUETTE_DATA_DIR": str(data_dir),
            "ETIQUETTE_OPERATOR_TOKEN": TOKEN,
            "ETIQUETTE_SPEED": "5",
            "ETIQUETTE_WRITER_INTERVAL": "0.05",
            "ETIQUETTE_GC_FREEZE": "true",  # as shipped (the test session turns it off)
        }
        env.pop("DATABASE_URL", None)
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "app.cli",
                "serve",
                "--scenario",
                "walking-talk",
                "--port",
                str(self.port),
            ],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self.http = httpx.Client(base_url=f"http://127.0.0.1:{self.port}", timeout=10)
        wait_for(self._up, timeout=120, step=0.2)

    def _up(self) -> bool:
        if self.proc.poll() is not None:
            pytest.fail(
                f"server exited early:\n{self.proc.stdout.read() if self.proc.stdout else ''}"
            )
        try:
            return self.http.get("/api/health").status_code == 200
        except httpx.TransportError:
            return False

    def get(self, url: str, **kw: Any) -> Any:
        return self.http.get(url, **kw).json()

    def stop(self, sig: int) -> tuple[int, str]:
        self.proc.send_signal(sig)
        out, _ = self.proc.communicate(timeout=30)
        self.http.close()
        return self.proc.returncode, out


def test_serve_survives_a_crash_and_shuts_down_cleanly(tmp_path: Path) -> None:
    server = Server(tmp_path)
    try:
        r = server.http.post(
            "/api/trials", json={"scenario": "walking-talk", "method": "social"}, headers=AUTH
        )
        assert r.status_code == 201, r.text
        tid = r.json()["id"]
        wait_for(lambda: server.get(f"/api/trials/{tid}")["samples"] > 20, timeout=30)
        health = server.get("/api/health")
        nav_pid = health["nav"]["pid"]
        assert nav_pid not in (None, server.proc.pid)  # the loop runs in a child process
        # both processes took their start-up heap out of the collector's full passes
        assert health["process"]["pid"] == server.proc.pid
        assert health["process"]["gc_frozen"] > 10_000 and health["nav"]["gc_frozen"] > 10_000
        time.sleep(0.3)
    finally:
        server.stop(signal.SIGKILL)
    wait_for(lambda: not alive(nav_pid), timeout=10)  # the child dies with the server
    # the next start marks it aborted and keeps (and scores) what was written
    server = Server(tmp_path)
    try:
        trial = server.get(f"/api/trials/{tid}")
        assert trial["status"] == "aborted" and trial["samples"] > 20
        assert trial["nt"] is not None
        seqs = [s["seq"] for s in server.get(f"/api/trials/{tid}/samples")["data"]]
        assert seqs == list(range(len(seqs)))
        r = server.http.post(
            "/api/trials", json={"scenario": "walking-talk", "method": "social"}, headers=AUTH
        )
        second = r.json()["id"]
        wait_for(lambda: server.get(f"/api/trials/{second}")["samples"] > 5, timeout=30)
    finally:
        code, out = server.stop(signal.SIGTERM)
    # uvicorn re-raises the signal after its graceful shutdown
    assert code in (0, -signal.SIGTERM), out
    assert "Application shutdown complete" in out
    with sqlite3.connect(tmp_path / "etiquette.db") as db:
        status, outcome = db.execute(
            "SELECT status, outcome FROM trials WHERE id = ?", (second,)
        ).fetchone()
    assert (status, outcome) == ("aborted", "the server shut down during the trial")
