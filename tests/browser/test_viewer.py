#!/usr/bin/env python3
"""The live viewer in a real browser: headless Chromium opens the page of
`graspflow run --view` and this test reads what the page shows through the
Chrome DevTools Protocol (a WebSocket; the client below is the standard
library's sockets): the connection, the mode text, the frame counter, every
overlay image shown, and a screenshot whose overlay region is compared with
a golden image within a tolerance.

    python3 tests/browser/test_viewer.py GRASPFLOW_CLI CHROMIUM [--update-golden]

The run: the first 30 frames of the simulated tabletop approach (seeded)
with --view-wait (the run starts when the page has subscribed), --realtime
and --view-fps 1000 (no frame is held back by the rate), so what the page
ends with is deterministic: frame 29, mode tabletop, frame 29's overlay.
"""
import base64
import io
import json
import os
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request

from PIL import Image, ImageChops

SOURCE = os.environ.get("GRASPFLOW_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
GOLDEN = os.path.join(SOURCE, "tests", "data", "golden", "viewer_table_objects_frame29.png")


class WebSocket:
    """A minimal RFC 6455 client: text frames out (masked), frames in."""

    def __init__(self, url, subprotocol=None):
        assert url.startswith("ws://")
        hostport, _, path = url[5:].partition("/")
        host, _, port = hostport.partition(":")
        self.sock = socket.create_connection((host, int(port)), timeout=30)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET /{path} HTTP/1.1\r\nHost: {hostport}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           + (f"Sec-WebSocket-Protocol: {subprotocol}\r\n" if subprotocol else "")
                           + "Sec-WebSocket-Version: 13\r\n\r\n").encode())
        response = b""
        while b"\r\n\r\n" not in response:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise RuntimeError("devtools closed the handshake")
            response += chunk
        if b" 101 " not in response.split(b"\r\n")[0]:
            raise RuntimeError("devtools refused the WebSocket: " + response.decode(errors="replace"))
        self.buffer = response.split(b"\r\n\r\n", 1)[1]

    def send(self, text):
        data = text.encode()
        head = bytearray([0x81])
        if len(data) < 126:
            head.append(0x80 | len(data))
        elif len(data) < 65536:
            head += bytes([0x80 | 126]) + struct.pack(">H", len(data))
        else:
            head += bytes([0x80 | 127]) + struct.pack(">Q", len(data))
        mask = os.urandom(4)
        self.sock.sendall(bytes(head) + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))

    def _read(self, n):
        while len(self.buffer) < n:
            chunk = self.sock.recv(1 << 16)
            if not chunk:
                raise RuntimeError("devtools closed the connection")
            self.buffer += chunk
        out, self.buffer = self.buffer[:n], self.buffer[n:]
        return out

    def recv_any(self):
        """The next message: ("text", str), ("binary", bytes) or ("close", b"")."""
        message, kind = b"", None
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8))[0]
            payload = self._read(n)
            opcode = b0 & 0x0F
            if opcode == 8:
                return "close", b""
            if opcode in (9, 10):  # ping / pong: not a message
                continue
            if opcode in (1, 2):
                kind = "text" if opcode == 1 else "binary"
            message += payload
            if b0 & 0x80:
                return kind, message.decode() if kind == "text" else message

    def recv(self):
        kind, data = self.recv_any()
        if kind != "text":
            raise RuntimeError("expected a text message, got " + kind)
        return data


class DevTools:
    def __init__(self, ws_url):
        self.ws = WebSocket(ws_url)
        self.next_id = 0

    def call(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]

    def evaluate(self, expression):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        return result["result"].get("value")


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def main():
    cli, chromium = sys.argv[1], sys.argv[2]
    update = "--update-golden" in sys.argv[3:]
    work = tempfile.mkdtemp(prefix="graspflow_browser_")
    run = subprocess.Popen(
        [cli, "--log-level", "info", "run", os.path.join(SOURCE, "graphs", "paper.yaml"), "--frames", "30",
         "--view", "0", "--view-wait", "60", "--view-fps", "1000", "--realtime",
         "--set", "overlay.enabled=false", "--set", "results.enabled=false"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=work)
    url = None
    log = []
    for line in run.stdout:
        log.append(line)
        if line.startswith("viewer: http://"):
            url = line.split(" ", 1)[1].strip()
            break
    if not url:
        fail("no viewer line:\n" + "".join(log))
    profile = os.path.join(work, "profile")
    browser = subprocess.Popen(
        [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-proxy-server", "--no-first-run",
         "--user-data-dir=" + profile, "--remote-debugging-port=0", "--window-size=1280,900",
         "--force-device-scale-factor=1", "--hide-scrollbars", url],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        port_file = os.path.join(profile, "DevToolsActivePort")
        for _ in range(300):
            if os.path.exists(port_file) and open(port_file).read().strip():
                break
            time.sleep(0.1)
        else:
            fail("chromium wrote no DevToolsActivePort")
        port = int(open(port_file).read().split()[0])
        opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # localhost, never a proxy
        page = None
        for _ in range(100):
            targets = json.loads(opener.open(f"http://127.0.0.1:{port}/json/list", timeout=10).read())
            page = next((t for t in targets if t.get("type") == "page" and t.get("url", "").startswith(url)), None)
            if page:
                break
            time.sleep(0.1)
        if not page:
            fail("no page target for " + url)
        tools = DevTools(page["webSocketDebuggerUrl"])
        state_js = ("document.getElementById('overlay') && JSON.stringify({status: document.getElementById('status').textContent,"
                    " mode: document.getElementById('mode').textContent,"
                    " frame: document.getElementById('frame').textContent,"
                    " images: document.getElementById('images').textContent,"
                    " loaded: document.getElementById('overlay').complete &&"
                    "         document.getElementById('overlay').naturalWidth})")
        seen = []
        state = {}
        deadline = time.time() + 60
        while time.time() < deadline:
            value = tools.evaluate(state_js)
            if value is None:  # the page is still loading
                time.sleep(0.05)
                continue
            state = json.loads(value)
            if not seen or seen[-1] != state:
                seen.append(state)
            if state["loaded"] and state["status"].startswith("disconnected"):
                break
            time.sleep(0.05)
        out, _ = run.communicate(timeout=60)
        log.append(out)
        if run.returncode != 0:
            fail(f"graspflow exited {run.returncode}:\n" + "".join(log))
        print("page states seen:", seen)
        if not any(s["status"] == "connected" for s in seen):
            fail("the page never showed 'connected'")
        # Every frame's decision arrives; images are the latest each time the
        # viewer's thread is free, the last frame's always among them.
        if state.get("mode") != "tabletop" or state.get("frame") != "29" or int(state.get("images", 0)) < 10:
            fail(f"the page ended with {state}; expected mode tabletop, frame 29, at least 10 of 30 images")
        if not state["status"].startswith("disconnected"):
            fail("the page did not notice the end of the run: " + state["status"])
        timeline = tools.evaluate(
            "(() => { const c = document.getElementById('timeline'); const d = c.getContext('2d')"
            ".getImageData(c.width - 3, 20, 3, 1).data; return Array.from(d); })()")
        # The last columns are tabletop's colour (#4aa3ff), one per frame.
        for k in range(3):
            if timeline[4 * k:4 * k + 3] != [0x4A, 0xA3, 0xFF]:
                fail(f"timeline column {k} is {timeline[4 * k:4 * k + 3]}, not tabletop's colour")
        rect = json.loads(tools.evaluate(
            "JSON.stringify(document.getElementById('overlay').getBoundingClientRect())"))
        shot = Image.open(io.BytesIO(base64.b64decode(tools.call("Page.captureScreenshot", format="png")["data"])))
        shot = shot.convert("RGB")
        box = (round(rect["left"]), round(rect["top"]), round(rect["left"] + rect["width"]),
               round(rect["top"] + rect["height"]))
        overlay = shot.crop(box)
        shot.save(os.path.join(work, "page.png"))
        if update:
            os.makedirs(os.path.dirname(GOLDEN), exist_ok=True)
            overlay.save(GOLDEN)
            print("wrote", GOLDEN)
            return
        golden = Image.open(GOLDEN).convert("RGB")
        if golden.size != overlay.size:
            fail(f"the overlay shows {overlay.size}, the golden is {golden.size}")
        diff = ImageChops.difference(golden, overlay)
        hist = diff.convert("L").histogram()
        pixels = overlay.size[0] * overlay.size[1]
        off = sum(hist[8:])  # pixels more than 8 grey levels apart
        mean = sum(i * h for i, h in enumerate(hist)) / pixels
        print(f"overlay {overlay.size}: mean difference {mean:.3f}, {off} of {pixels} pixels off by > 8")
        # A lossless PNG shown 1:1: equal but for the browser's colour handling.
        if mean > 1.0 or off > pixels // 200:
            overlay.save(os.path.join(work, "overlay_seen.png"))
            fail(f"the overlay differs from {GOLDEN} (see {work})")
        print("PASS")
    finally:
        browser.kill()
        browser.wait()
        if run.poll() is None:
            run.kill()
        if "--keep" not in sys.argv:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
