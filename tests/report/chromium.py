"""Open a page in headless Chromium over the DevTools protocol (a pipe: no port, no extra package).

:func:`render` loads a page, waits for its load event and for every image to decode, and
returns what a person would notice: a full-page screenshot (PNG bytes), each image's natural
size, and every console error, uncaught exception and failed load the browser logged.

Chromium is started with ``--remote-debugging-pipe``: it reads protocol messages (JSON, each
ended by a NUL byte) from file descriptor 3 and writes its answers and events to 4.
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: Debian's chromium package installs /usr/bin/chromium; other names, in order.
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
IMAGES_SCRIPT = """
(async () => {
  const images = Array.from(document.images);
  await Promise.all(images.map(img => img.decode().catch(() => null)));
  return JSON.stringify({
    images: images.map(img => ({alt: img.alt, complete: img.complete,
                                naturalWidth: img.naturalWidth, naturalHeight: img.naturalHeight})),
    height: document.documentElement.scrollHeight,
    text: document.body ? document.body.innerText.length : 0,
    title: document.title,
  });
})()
"""


class BrowserUnavailable(RuntimeError):
    """Chromium is missing or cannot start here; the message says why."""


@dataclass
class Rendered:
    screenshot: bytes
    images: list[dict[str, Any]]
    height: int
    text: int
    title: str
    errors: list[str] = field(default_factory=list)


def find_browser() -> str:
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    raise BrowserUnavailable(
        "no Chromium found (looked for " + ", ".join(BROWSERS) + "): install Debian's chromium "
        "(`make chromium` as root, or apt-get install chromium)"
    )


class _Pipe:
    def __init__(self, proc: subprocess.Popen, write_fd: int, read_fd: int, timeout: float) -> None:
        self.proc, self.write_fd, self.read_fd, self.timeout = proc, write_fd, read_fd, timeout
        self.buffer = b""
        self.next_id = 0
        self.events: list[dict[str, Any]] = []

    def send(self, method: str, params: dict[str, Any] | None = None, session: str | None = None) -> dict[str, Any]:
        self.next_id += 1
        message: dict[str, Any] = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.write_fd, json.dumps(message).encode() + b"\0")
        while True:
            reply = self._read()
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise BrowserUnavailable(f"Chromium refused {method}: {reply['error'].get('message')}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method: str) -> dict[str, Any]:
        for i, event in enumerate(self.events):
            if event.get("method") == method:
                return self.events.pop(i)
        while True:
            event = self._read()
            if event.get("method") == method:
                return event
            self.events.append(event)

    def _read(self) -> dict[str, Any]:
        deadline = time.monotonic() + self.timeout
        while b"\0" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserUnavailable(f"Chromium did not answer within {self.timeout:.0f} s")
            ready, _, _ = select.select([self.read_fd], [], [], left)
            if not ready:
                continue
            chunk = os.read(self.read_fd, 1 << 20)
            if not chunk:
                raise BrowserUnavailable(f"Chromium closed the DevTools pipe (exit status {self.proc.poll()})")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)


def _errors(events: list[dict[str, Any]]) -> list[str]:
    found = []
    for event in events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            found.append("console." + params["type"] + ": " + " ".join(str(a.get("value", a.get("description")))
                                                                      for a in params.get("args", [])))
        elif method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            found.append("exception: " + str(details.get("exception", {}).get("description", details.get("text"))))
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            entry = params["entry"]
            found.append(f"log ({entry.get('source')}): {entry.get('text')} {entry.get('url', '')}".strip())
    return found


def render(page: Path, width: int = 1280, height: int = 900, timeout: float = 60.0) -> Rendered:
    """Load ``page`` (a local file) and report what rendered; raises :class:`BrowserUnavailable`."""
    browser = find_browser()
    profile = tempfile.TemporaryDirectory(prefix="gaitforge-chromium-")
    to_browser_r, to_browser_w = os.pipe()
    from_browser_r, from_browser_w = os.pipe()
    # Chromium reads fd 3 and writes fd 4: map the pipe ends there in the child
    fds = {3: to_browser_r, 4: from_browser_w}

    def child_fds() -> None:
        # first out of the way (a source may itself be 3 or 4), then onto 3 and 4
        high = {target: os.dup(source) for target, source in fds.items()}
        for target, source in high.items():
            os.dup2(source, target)

    args = [browser, "--headless=new", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
            "--no-first-run", "--no-default-browser-check", "--disable-extensions", "--mute-audio",
            "--user-data-dir=" + profile.name, f"--window-size={width},{height}",
            "about:blank"]
    try:
        proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                preexec_fn=child_fds, pass_fds=(3, 4))  # noqa: PLW1509 - dup/dup2 only
    except OSError as exc:
        raise BrowserUnavailable(f"cannot start {browser}: {exc}") from None
    os.close(to_browser_r)
    os.close(from_browser_w)
    pipe = _Pipe(proc, to_browser_w, from_browser_r, timeout)
    try:
        try:
            target = pipe.send("Target.createTarget", {"url": "about:blank"})
        except BrowserUnavailable as exc:
            stderr = proc.stderr.read().decode(errors="replace") if proc.poll() is not None and proc.stderr else ""
            last = [line for line in stderr.splitlines() if line.strip()][-1:]
            raise BrowserUnavailable(f"{browser} did not start: {exc}" + (f" ({last[0]})" if last else "")) from None
        session = pipe.send("Target.attachToTarget", {"targetId": target["targetId"], "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            pipe.send(f"{domain}.enable", session=session)
        pipe.send("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False}, session=session)
        pipe.send("Page.navigate", {"url": page.resolve().as_uri()}, session=session)
        pipe.wait_for("Page.loadEventFired")
        result = pipe.send("Runtime.evaluate", {"expression": IMAGES_SCRIPT, "awaitPromise": True,
                                                "returnByValue": True}, session=session)
        if "exceptionDetails" in result:
            raise BrowserUnavailable(f"the check script failed: {result['exceptionDetails'].get('text')}")
        facts = json.loads(result["result"]["value"])
        shot = pipe.send("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": False}, session=session)
        errors = _errors(pipe.events)
        try:
            pipe.send("Browser.close")
        except BrowserUnavailable:
            pass
        return Rendered(base64.b64decode(shot["data"]), facts["images"], facts["height"], facts["text"],
                        facts["title"], errors)
    finally:
        os.close(to_browser_w)
        os.close(from_browser_r)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        profile.cleanup()
