"""Server load on loopback: the 10 Hz loop's punctuality under WebSocket and REST load.

Starts ``etiquette serve`` (real time, the simulator, a trial running so the writer
works too) as a separate process and measures three phases:

1. baseline: no clients;
2. 20 WebSocket clients on ``/api/live``;
3. the same 20 clients plus REST reads at 100 requests/s (state, health, trials, one
   trial, scenarios in turn), open loop.

Per phase: late ticks (a tick starting more than 10 % of a period after its slot, plus
skipped slots) from ``/api/health``, frames per second and missed frames per client,
and REST latency percentiles. Targets: late ticks < 5 % with 20 clients; REST p99 < 50 ms
at 100 requests/s.

    python -m benchmarks.bench_server [--seconds 20] [--clients 20] [--rate 100]
                                      [--server-cpu N] [--client-cpu 0]
                                      [--mode both|process|thread]

The load generator is pinned to CPU 0; the server may use every core (``--server-cpu 1``
pins both its processes to one core: a stress case where they take turns on it).

The server runs the nav loop in a child process by default; ``--mode both`` (the default)
also measures it with the loop in the API's process, as the reference, and prints the
ratio of the two REST p99 figures.

``--api-cpu`` measures instead what one request costs the API process in CPU, by URL,
with the read cache off (``ETIQUETTE_READ_CACHE_TTL=0``, the reference) and on, in the
same run: sequential requests at a poller's pace while a trial runs.

The machine may be shared: repeat (``--repeat``), and read the medians.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import dataclass, field

import httpx
import numpy as np
from websockets.asyncio.client import connect

TOKEN = "bench-operator-token-0123456789"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
SCENARIO = "walking-talk"
LATE_TARGET = 0.05
P99_TARGET_MS = 50.0
SEQ = re.compile(r'\{"seq":(\d+)')
CONNECTIONS = 16
"""keep-alive connections of the REST load generator"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def start_server(
    port: int, data_dir: str, cpu: int | None, mode: str, extra: dict[str, str] | None = None
) -> subprocess.Popen[bytes]:
    env = {
        **os.environ,
        **(extra or {}),
        "ETIQUETTE_DATA_DIR": data_dir,
        "ETIQUETTE_OPERATOR_TOKEN": TOKEN,
        "ETIQUETTE_SPEED": "1",
        "ETIQUETTE_NAV_PROCESS": "true" if mode == "process" else "false",
    }
    env.pop("DATABASE_URL", None)
    cmd = [sys.executable, "-m", "app.cli", "serve", "--scenario", SCENARIO, "--port", str(port)]
    if cpu is not None and cpu >= 0:
        cmd = ["taskset", "-c", str(cpu), *cmd]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@dataclass
class Phase:
    name: str
    ticks: int = 0
    late: int = 0
    frames: list[int] = field(default_factory=list)
    missed: list[int] = field(default_factory=list)
    latencies: list[float] = field(default_factory=list)
    by_url: dict[str, list[float]] = field(default_factory=dict)
    errors: int = 0
    sent_at: list[float] = field(default_factory=list)
    cpu: tuple[float, ...] = ()
    """CPU use of the server's process and of its nav child [cores]"""
    lags: list[float] = field(default_factory=list)
    """the load generator's own event-loop lag [s] (how late a 10 ms sleep wakes)"""
    seconds: float = 0.0

    @property
    def late_ratio(self) -> float:
        return self.late / self.ticks if self.ticks else 0.0

    def report(self) -> str:
        parts = [
            f"{self.name:<22} ticks {self.ticks:4d}  late {self.late:3d} "
            f"({100 * self.late_ratio:5.2f} %, target < {100 * LATE_TARGET:.0f} %)"
        ]
        if self.cpu:
            parts.append(
                f"  cpu: API process {100 * self.cpu[0]:3.0f} %, nav child "
                f"{100 * self.cpu[1]:3.0f} % of a core"
            )
        if self.frames:
            fps = [f / self.seconds for f in self.frames]
            parts.append(
                f"  ws: {len(self.frames)} clients, {statistics.median(fps):5.2f} frames/s "
                f"(min {min(fps):5.2f}), missed median {statistics.median(self.missed):.0f}"
            )
        if self.lags:
            lag = np.array(self.lags) * 1e3
            parts.append(
                f"  load generator's loop lag: p50 {np.percentile(lag, 50):5.1f} ms, "
                f"p99 {np.percentile(lag, 99):5.1f} ms, max {lag.max():5.1f} ms"
            )
        if self.latencies:
            ms = np.array(self.latencies) * 1e3
            parts.append(
                f"  rest: {len(ms)} requests ({len(ms) / self.seconds:5.1f}/s), "
                f"p50 {np.percentile(ms, 50):5.1f} ms, p95 {np.percentile(ms, 95):5.1f} ms, "
                f"p99 {np.percentile(ms, 99):5.1f} ms (target < {P99_TARGET_MS:.0f}), "
                f"errors {self.errors}"
            )
            slow = np.array(self.latencies) * 1e3 > P99_TARGET_MS
            if slow.any():
                t = np.array(self.sent_at)
                seconds = np.floor(t[slow] - t.min()).astype(int)
                busiest = np.bincount(seconds)
                parts.append(
                    f"    over {P99_TARGET_MS:.0f} ms: {int(slow.sum())} requests in "
                    f"{int((busiest > 0).sum())} of {int(np.ceil(t.max() - t.min()))} seconds "
                    f"(most in one second: {int(busiest.max())})"
                )
            for url, values in sorted(self.by_url.items()):
                v = np.array(values) * 1e3
                parts.append(
                    f"    {url:<26} p50 {np.percentile(v, 50):5.1f} ms, "
                    f"p99 {np.percentile(v, 99):5.1f} ms"
                )
        return "\n".join(parts)


class Bench:
    def __init__(self, port: int, pid: int | None = None) -> None:
        self.port = port
        self.pid = pid
        """the server's process (its CPU per phase is reported, the nav child's apart)"""
        self.base = f"http://127.0.0.1:{port}"
        self.ws_url = f"ws://127.0.0.1:{port}/api/live"
        self.http = httpx.AsyncClient(base_url=self.base, timeout=10)
        self.trial_id: int | None = None

    async def wait_up(self, timeout: float = 180.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                if (await self.http.get("/api/health")).status_code == 200:
                    return
            except httpx.TransportError:
                pass
            await asyncio.sleep(0.3)
        raise RuntimeError("the server did not start")

    async def loop_counters(self) -> tuple[int, int]:
        nav = (await self.http.get("/api/health")).json()["nav"]
        return nav["ticks"] + nav["skipped"], nav["late"] + nav["skipped"]

    async def keep_navigating(self, stop: asyncio.Event) -> None:
        """A trial at first; after it ends, goals back and forth so the stack keeps working."""
        r = await self.http.post(
            "/api/trials", json={"scenario": SCENARIO, "method": "social"}, headers=AUTH
        )
        r.raise_for_status()
        self.trial_id = r.json()["id"]
        goals = [(0.5, 0.0), (12.0, 0.0)]
        k = 0
        while not stop.is_set():
            state = (await self.http.get("/api/state")).json()
            if state["trial"] is None and state["status"] in ("goal_reached", "idle", "no_path"):
                x, y = goals[k % 2]
                k += 1
                await self.http.post("/api/goals", json={"x": x, "y": y}, headers=AUTH)
            await asyncio.sleep(0.5)

    async def ws_client(self, stop: asyncio.Event, counts: list[int], k: int) -> None:
        last = None
        async with connect(self.ws_url, max_size=None, compression=None) as ws:
            while not stop.is_set():
                try:
                    text = await asyncio.wait_for(ws.recv(), 1.0)
                except TimeoutError:
                    continue
                seq = int(SEQ.match(text).group(1))  # type: ignore[union-attr]
                counts[2 * k] += 1
                if last is not None and seq > last + 1:
                    counts[2 * k + 1] += seq - last - 1
                last = seq

    def rest_urls(self) -> list[str]:
        """The polled reads: state, health, the trial list, scenarios, the first trial."""
        urls = ["/api/state", "/api/health", "/api/trials?limit=20", "/api/scenarios"]
        if self.trial_id is not None:
            urls.append(f"/api/trials/{self.trial_id}")
        return urls

    async def rest_load(self, stop: asyncio.Event, rate: float, phase: Phase) -> None:
        """Open-loop GETs at ``rate`` over a pool of keep-alive connections (a minimal
        HTTP/1.1 client, so that the load generator itself stays light)."""
        urls = self.rest_urls()
        pool: asyncio.Queue[tuple[asyncio.StreamReader, asyncio.StreamWriter]] = asyncio.Queue()
        conns = []
        for _ in range(CONNECTIONS):
            conn = await asyncio.open_connection("127.0.0.1", self.port)
            conns.append(conn)
            pool.put_nowait(conn)

        async def one(url: str) -> None:
            t0 = time.perf_counter()
            reader, writer = await pool.get()
            try:
                writer.write(f"GET {url} HTTP/1.1\r\nHost: bench\r\n\r\n".encode())
                status = int((await reader.readline()).split()[1])
                length = 0
                while (line := await reader.readline()) not in (b"\r\n", b""):
                    name, _, value = line.decode("latin-1").partition(":")
                    if name.lower() == "content-length":
                        length = int(value)
                await reader.readexactly(length)
                if status != 200:
                    phase.errors += 1
            except (OSError, ValueError, IndexError, asyncio.IncompleteReadError):
                phase.errors += 1
            finally:
                pool.put_nowait((reader, writer))
            dt = time.perf_counter() - t0
            phase.latencies.append(dt)
            phase.sent_at.append(t0)
            phase.by_url.setdefault(url, []).append(dt)

        tasks: set[asyncio.Task[None]] = set()
        start = time.perf_counter()
        n = 0
        while not stop.is_set():
            delay = start + n / rate - time.perf_counter()
            if delay > 0:
                await asyncio.sleep(delay)
            task = asyncio.create_task(one(urls[n % len(urls)]))
            tasks.add(task)
            task.add_done_callback(tasks.discard)
            n += 1
        if tasks:
            await asyncio.gather(*tasks)
        for _, writer in conns:
            writer.close()

    async def lag_monitor(self, stop: asyncio.Event, phase: Phase) -> None:
        """How late this process's event loop wakes: a latency figure includes it."""
        while not stop.is_set():
            t0 = time.perf_counter()
            await asyncio.sleep(0.01)
            phase.lags.append(time.perf_counter() - t0 - 0.01)

    def server_cpu(self) -> tuple[float, float]:
        """CPU seconds so far of the server's process and of its children (the nav
        process when it runs apart)."""
        if self.pid is None:
            return (0.0, 0.0)
        children: list[int] = []
        for task in os.listdir(f"/proc/{self.pid}/task"):
            try:
                with open(f"/proc/{self.pid}/task/{task}/children") as f:
                    children += [int(c) for c in f.read().split()]
            except OSError:
                continue

        def cpu(pid: int) -> float:
            try:
                return process_cpu(pid)
            except OSError:  # gone
                return 0.0

        return cpu(self.pid), sum(cpu(c) for c in children)

    async def phase(self, name: str, seconds: float, clients: int, rate: float) -> Phase:
        phase = Phase(name, seconds=seconds)
        stop = asyncio.Event()
        counts = [0] * (2 * clients)
        workers = [asyncio.create_task(self.ws_client(stop, counts, k)) for k in range(clients)]
        await asyncio.sleep(1.0)  # connected and streaming before the window opens
        counts[:] = [0] * (2 * clients)
        t0, l0 = await self.loop_counters()
        cpu0, wall0 = self.server_cpu(), time.perf_counter()
        workers.append(asyncio.create_task(self.lag_monitor(stop, phase)))
        if rate > 0:
            workers.append(asyncio.create_task(self.rest_load(stop, rate, phase)))
        await asyncio.sleep(seconds)
        t1, l1 = await self.loop_counters()
        cpu1, wall1 = self.server_cpu(), time.perf_counter()
        phase.cpu = tuple((b - a) / (wall1 - wall0) for a, b in zip(cpu0, cpu1, strict=True))
        phase.frames = counts[0::2]
        phase.missed = counts[1::2]
        stop.set()
        await asyncio.gather(*workers)
        phase.ticks, phase.late = t1 - t0, l1 - l0
        return phase


@asynccontextmanager
async def navigating_server(
    args: argparse.Namespace, mode: str, extra: dict[str, str] | None = None
) -> AsyncIterator[Bench]:
    """``etiquette serve`` on a fresh data dir, up, with a trial (then goals) keeping the
    stack busy; this process pinned to ``--client-cpu``. Stopped on exit."""
    port = free_port()
    with tempfile.TemporaryDirectory(prefix="etiquette-bench-") as data:
        proc = start_server(port, data, args.server_cpu, mode, extra)
        try:
            if args.client_cpu is not None and args.client_cpu >= 0:
                os.sched_setaffinity(0, {args.client_cpu})
            bench = Bench(port, proc.pid)
            await bench.wait_up()
            stop = asyncio.Event()
            driver = asyncio.create_task(bench.keep_navigating(stop))
            await asyncio.sleep(2.0)
            yield bench
            stop.set()
            await driver
            await bench.http.aclose()
        finally:
            proc.terminate()
            proc.wait(30)


async def run(args: argparse.Namespace, mode: str) -> list[Phase]:
    async with navigating_server(args, mode) as bench:
        return [
            await bench.phase("baseline", args.seconds, 0, 0),
            await bench.phase(f"{args.clients} ws clients", args.seconds, args.clients, 0),
            await bench.phase(
                f"{args.clients} ws + {args.rate:.0f} req/s",
                args.seconds,
                args.clients,
                args.rate,
            ),
        ]


def process_cpu(pid: int) -> float:
    """User + system CPU seconds of one process (not its children)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


async def api_cpu_run(args: argparse.Namespace, ttl: str) -> dict[str, float]:
    """CPU of the API process per request [ms], by URL, with the read cache's ttl."""
    async with navigating_server(args, "process", {"ETIQUETTE_READ_CACHE_TTL": ttl}) as bench:
        assert bench.pid is not None
        pid = bench.pid
        await asyncio.sleep(1.0)
        # what the process spends with no requests (receiving the child's ticks)
        c0, t0 = process_cpu(pid), time.perf_counter()
        await asyncio.sleep(2.0)
        idle = (process_cpu(pid) - c0) / (time.perf_counter() - t0)
        per_request: dict[str, float] = {}
        for url in bench.rest_urls():
            c0, t0 = process_cpu(pid), time.perf_counter()
            for _ in range(args.api_requests):
                (await bench.http.get(url)).raise_for_status()
                await asyncio.sleep(0.01)  # a poller's pace, so the cache sees commits
            used = process_cpu(pid) - c0 - idle * (time.perf_counter() - t0)
            name = url.split("?")[0].replace(str(bench.trial_id), "{id}")
            per_request[name] = 1e3 * used / args.api_requests
        return per_request


def api_cpu(args: argparse.Namespace) -> int:
    """The API process's CPU per request, read cache off (reference) and on, same run."""
    off = asyncio.run(api_cpu_run(args, "0"))
    on = asyncio.run(api_cpu_run(args, str(args.cache_ttl)))
    print(
        f"API process CPU per request [ms], {args.api_requests} sequential requests per URL "
        f"while a trial runs (idle CPU subtracted)"
    )
    print(f"  {'url':<22} {'cache off':>9} {'cache on':>9} {'off / on':>8}")
    for url in off:
        print(f"  {url:<22} {off[url]:9.2f} {on[url]:9.2f} {off[url] / max(on[url], 1e-3):7.1f}x")
    total_off, total_on = sum(off.values()), sum(on.values())
    print(
        f"  {'one of each':<22} {total_off:9.2f} {total_on:9.2f} "
        f"{total_off / max(total_on, 1e-3):7.1f}x   "
        f"(100 req/s of this mix: {total_off * 20 / 10:.0f} % / {total_on * 20 / 10:.0f} % "
        "of a core)"
    )
    return 0


def p99_ms(phase: Phase) -> float:
    return float(np.percentile(np.array(phase.latencies) * 1e3, 99)) if phase.latencies else 0.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="length of each phase")
    parser.add_argument("--clients", type=int, default=20)
    parser.add_argument("--rate", type=float, default=100.0, help="REST requests per second")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument(
        "--mode",
        choices=("process", "thread", "both"),
        default="both",
        help="the nav loop in its own process (the server's default), in the API's process "
        "(ETIQUETTE_NAV_PROCESS=false, the reference), or both in turn",
    )
    cpus = os.cpu_count() or 1
    parser.add_argument(
        "--server-cpu",
        type=int,
        default=None,
        help="pin the server (both its processes) to this CPU (taskset), e.g. 1 for the "
        "one-core stress case; default (or -1): not pinned, as the server is deployed",
    )
    parser.add_argument(
        "--client-cpu",
        type=int,
        default=0 if cpus > 1 else None,
        help="pin the load generator to this CPU; -1 = not pinned",
    )
    parser.add_argument(
        "--api-cpu",
        action="store_true",
        help="instead of the load phases: the API process's CPU per request by URL, with "
        "the read cache off (the reference) and on",
    )
    parser.add_argument("--api-requests", type=int, default=200)
    parser.add_argument("--cache-ttl", type=float, default=1.0)
    args = parser.parse_args()
    if args.api_cpu:
        return api_cpu(args)
    modes = ("thread", "process") if args.mode == "both" else (args.mode,)
    results: dict[str, list[list[Phase]]] = {m: [] for m in modes}
    for i in range(args.repeat):
        for mode in modes:
            phases = asyncio.run(run(args, mode))
            print(f"run {i + 1}/{args.repeat}, nav loop in its own {mode} (machine may be shared)")
            for p in phases:
                print(p.report())
            results[mode].append(phases)
    print("medians over runs:" if args.repeat > 1 else "summary:")
    for mode in modes:
        runs = results[mode]
        for k, name in enumerate(p.name for p in runs[0]):
            late = statistics.median(r[k].late_ratio for r in runs)
            line = f"  {mode:<7} {name:<22} late {100 * late:5.2f} %"
            if runs[0][k].latencies:
                line += f", REST p99 {statistics.median(p99_ms(r[k]) for r in runs):6.1f} ms"
            print(line)
    if len(modes) == 2:
        thread = statistics.median(p99_ms(r[2]) for r in results["thread"])
        process = statistics.median(p99_ms(r[2]) for r in results["process"])
        print(f"REST p99 under load, thread / process: {thread / max(process, 1e-9):5.1f} x")
    last = results[modes[-1]][-1]
    ok = last[1].late_ratio < LATE_TARGET and last[2].late_ratio < LATE_TARGET
    if last[2].latencies:
        ok = ok and p99_ms(last[2]) < P99_TARGET_MS
    print(f"targets ({modes[-1]}) met" if ok else f"targets ({modes[-1]}) NOT met")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
