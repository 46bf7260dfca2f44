"""Start the real attituded binary on the simulator and talk to its real Unix socket.

Used by the integration tests; standard library only.
"""
import json
import os
import signal
import socket
import subprocess
import tempfile
import time

ATTITUDED = os.environ.get("ATTITUDED", "attituded")
ATTITUDECTL = os.environ.get("ATTITUDECTL", "attitudectl")
# The loop runs SCHED_FIFO where the privilege exists (root in CI), as it does under
# systemd: the zero-overrun checks are about the daemon, not about a busy test machine.
LOOP_PRIORITY = int(os.environ.get("ATT_TEST_PRIORITY", "50" if os.geteuid() == 0 else "0"))

BASE_CONFIG = """
[sensor]
driver = "sim"
[sensor.sim]
{sim}
[loop]
rate_hz = {rate_hz}
priority = {priority}
[filter]
{filter}
[tempcal]
{tempcal}
[can]
enabled = false
[socket]
path = "{sock}"
max_clients = {max_clients}
{socket}
"""


class Client:
    def __init__(self, path, timeout=15.0):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(timeout)
        self.sock.connect(path)
        self.buf = b""
        self.version = self.next()

    def send(self, obj_or_text):
        data = obj_or_text if isinstance(obj_or_text, (bytes, bytearray)) else (
            (obj_or_text if isinstance(obj_or_text, str) else json.dumps(obj_or_text)) + "\n").encode()
        self.sock.sendall(data)

    def next_line(self):
        while b"\n" not in self.buf:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise EOFError("connection closed by the daemon")
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return line.decode()

    def next(self):
        return json.loads(self.next_line())

    def next_of(self, cls, limit=10000):
        for _ in range(limit):
            m = self.next()
            if m["class"] == cls:
                return m
        raise AssertionError("no %s message" % cls)

    def request(self, cmd, cls):
        self.send(cmd)
        return self.next_of(cls)

    def closed(self, timeout=3.0):
        """True when the daemon closes the connection within timeout (data is drained)."""
        end = time.monotonic() + timeout
        self.sock.settimeout(0.2)
        while time.monotonic() < end:
            try:
                chunk = self.sock.recv(65536)
            except socket.timeout:
                continue
            except ConnectionResetError:
                return True
            if not chunk:
                return True
            self.buf += chunk
        return False

    def close(self):
        self.sock.close()


class Daemon:
    """One attituded process with its own config, socket and log in a temp dir."""

    def __init__(self, sim='scenario = "rest"', rate_hz=200, filter="", tempcal="", socket_extra="",
                 max_clients=32, extra_env=None):
        self.dir = tempfile.mkdtemp(prefix="attituded-it-")
        self.sock = os.path.join(self.dir, "attituded.sock")
        self.config = os.path.join(self.dir, "attituded.toml")
        self.write_config(sim=sim, rate_hz=rate_hz, filter=filter, tempcal=tempcal,
                          socket_extra=socket_extra, max_clients=max_clients)
        self.log_path = os.path.join(self.dir, "attituded.log")
        self.log = open(self.log_path, "w")
        env = dict(os.environ)
        env.update(extra_env or {})
        self.proc = subprocess.Popen([ATTITUDED, "--config", self.config], stdout=self.log,
                                     stderr=subprocess.STDOUT, env=env)
        end = time.monotonic() + 10
        while not os.path.exists(self.sock):
            if self.proc.poll() is not None:
                raise RuntimeError("attituded exited with %d:\n%s" % (self.proc.returncode, self.log_text()))
            if time.monotonic() > end:
                raise RuntimeError("attituded did not create its socket:\n" + self.log_text())
            time.sleep(0.02)
        # Serve the tests a daemon that has its first sample ("get" answers ERROR
        # "no attitude yet" before it).
        while time.monotonic() < end:
            c = Client(self.sock)
            c.send({"cmd": "get"})
            first = c.next()
            c.close()
            if first["class"] == "ATTITUDE":
                break
            time.sleep(0.02)

    def write_config(self, sim='scenario = "rest"', rate_hz=200, filter="", tempcal="", socket_extra="",
                     max_clients=32):
        with open(self.config, "w") as f:
            f.write(BASE_CONFIG.format(sim=sim, rate_hz=rate_hz, filter=filter, tempcal=tempcal,
                                       priority=LOOP_PRIORITY,
                                       sock=self.sock, max_clients=max_clients, socket=socket_extra))

    def client(self):
        return Client(self.sock)

    def stats(self):
        c = self.client()
        try:
            return c.request({"cmd": "stats"}, "STATS")
        finally:
            c.close()

    def log_text(self):
        if not self.log.closed:
            self.log.flush()
        with open(self.log_path) as f:
            return f.read()

    def stop(self, sig=signal.SIGTERM, timeout=10):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        return self.proc.returncode

    def rss_kib(self):
        with open("/proc/%d/status" % self.proc.pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def fd_count(self):
        return len(os.listdir("/proc/%d/fd" % self.proc.pid))
