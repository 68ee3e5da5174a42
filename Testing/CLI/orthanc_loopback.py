"""A real Orthanc (Debian's `orthanc`) on loopback for the DICOM export's tests and benchmark:
its own config and storage in a temporary folder, free ports, started and stopped by its PID,
queried through its REST API (urllib only)."""
import json
import os
import socket
import subprocess
import time
import urllib.request


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Orthanc:
    def __init__(self, folder, aet="ORTHANC", check_called_aet=True, nodelay=True):
        self.folder, self.aet, self.nodelay = folder, aet, nodelay
        self.dicom_port, self.http_port = free_port(), free_port()
        os.makedirs(folder, exist_ok=True)
        self.config = os.path.join(folder, "orthanc.json")
        with open(self.config, "w") as f:
            json.dump({"Name": "NeuroGlowTest", "DicomAet": aet, "DicomPort": self.dicom_port,
                       "HttpPort": self.http_port, "RemoteAccessAllowed": False, "AuthenticationEnabled": False,
                       "StorageDirectory": os.path.join(folder, "storage"),
                       "IndexDirectory": os.path.join(folder, "index"),
                       "DicomCheckCalledAet": check_called_aet, "Plugins": [], "HttpServerEnabled": True,
                       "DicomServerEnabled": True, "StableAge": 1}, f)
        self.process = None

    def node(self, aet=None):
        return "%s@127.0.0.1:%d" % (aet or self.aet, self.dicom_port)

    def start(self, timeout=30.0):
        self.log = open(os.path.join(self.folder, "orthanc.log"), "ab")
        # TCP_NODELAY=1: Debian's DCMTK (inside Orthanc) otherwise leaves Nagle's algorithm on,
        # and every C-STORE response waits ~40 ms for a delayed ACK (the benchmark measures both).
        env = dict(os.environ, TCP_NODELAY="1" if self.nodelay else "0")
        self.process = subprocess.Popen(["Orthanc", self.config], stdout=self.log, stderr=subprocess.STDOUT, env=env)
        deadline = time.time() + timeout
        while time.time() < deadline:
            try:
                self.get("/system")
                return
            except OSError:
                if self.process.poll() is not None:
                    raise RuntimeError("Orthanc exited (see %s/orthanc.log)" % self.folder)
                time.sleep(0.1)
        raise RuntimeError("Orthanc did not answer on port %d" % self.http_port)

    def stop(self):
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.process = None
        self.log.close()

    def raw(self, path):
        with urllib.request.urlopen("http://127.0.0.1:%d%s" % (self.http_port, path), timeout=30) as r:
            return r.read()

    def get(self, path):
        return json.loads(self.raw(path))

    def instances(self):
        """{SOPInstanceUID: (Orthanc ID, simplified tags)} of every instance stored."""
        found = {}
        for oid in self.get("/instances"):
            tags = self.get("/instances/%s/simplified-tags" % oid)
            found.setdefault(tags["SOPInstanceUID"], []).append((oid, tags))
        return found
