"""A real hopper-server on a free loopback port with an SQLite file in a temp dir, and a real
hopper-worker: the binaries ctest names in HOPPER_SERVER_BINARY and HOPPER_WORKER_BINARY."""

import os
import subprocess
import time

import pytest

from hopper_client import Client

CLIENT_TOKEN = "client-token-0123456789"
WORKER_TOKEN = "worker-token-0123456789"

# A scene that runs in well under a second: 120 particles through a flat 5 d slot (the C++
# integration tests' tiny scene).
TINY_SCENE = {
    "name": "tiny",
    "particles": {"count": 120, "diameter_m": 0.002, "density_kg_m3": 2500},
    "material": {"youngs_modulus_pa": 5e7},
    "hopper": {"bin_width_m": 0.02, "bin_height_m": 0.06, "outlet_width_m": 0.01,
               "half_angle_deg": 90, "thickness_m": 0.005},
    "fill": {"max_settle_time_s": 0.5},
    "discharge": {"end_mass_fraction": 0.6},
}


def _private_file(path, text):
    with open(path, "w", encoding="utf-8") as file:
        file.write(text)
    os.chmod(path, 0o600)


class Service:
    def __init__(self, directory):
        self.dir = directory
        _private_file(directory / "tokens", f"client {CLIENT_TOKEN}\nworker {WORKER_TOKEN}\n")
        _private_file(directory / "client.token", CLIENT_TOKEN + "\n")
        _private_file(directory / "worker.token", WORKER_TOKEN + "\n")
        self.processes = []
        port_file = directory / "port"
        self.processes.append(self._start(
            [os.environ["HOPPER_SERVER_BINARY"], "--db", str(directory / "jobs.db"), "--listen",
             "127.0.0.1:0", "--tokens", str(directory / "tokens"), "--port-file", str(port_file)],
            "server.log"))
        deadline = time.monotonic() + 20
        while not (port_file.exists() and port_file.read_text().strip()):
            assert self.processes[0].poll() is None, (directory / "server.log").read_text()
            assert time.monotonic() < deadline, "the server did not write its port"
            time.sleep(0.05)
        self.address = "127.0.0.1:" + port_file.read_text().strip()

    def _start(self, args, log):
        with open(self.dir / log, "w", encoding="utf-8") as out:
            return subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT)

    def start_worker(self):
        self.processes.append(self._start(
            [os.environ["HOPPER_WORKER_BINARY"], "--server", self.address, "--token-file",
             str(self.dir / "worker.token"), "--worker-id", f"py{len(self.processes)}",
             "--idle-poll-s", "0.1"], f"worker{len(self.processes)}.log"))

    def client(self, token_file=None):
        return Client(self.address, str(token_file or self.dir / "client.token"))

    def stop(self):
        for process in reversed(self.processes):
            process.terminate()
        for process in self.processes:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()


@pytest.fixture
def service(tmp_path):
    running = Service(tmp_path)
    yield running
    running.stop()
