"""Headless Chromium driven over its DevTools pipe, for the replay page tests (no third-party client).

Chromium started with ``--remote-debugging-pipe`` reads DevTools commands, one JSON object ending
with a NUL byte each, on file descriptor 3 and answers on descriptor 4. That is enough to open a
page, evaluate an expression in it, send real mouse events and take a screenshot.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import select
import shlex
import shutil
import subprocess
import time
from typing import Any

FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--no-first-run",
    "--disable-component-update",
    "--disable-sync",
)


def chromium() -> str | None:
    """The Chromium executable, or ``None`` when none is installed."""
    return shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


class DevTools:
    """One headless Chromium process with one page; use as a context manager (closes the browser)."""

    def __init__(self, browser: str, profile: str, width: int = 1000, height: int = 700, timeout: float = 60.0):
        to_browser, self._to_browser = os.pipe()
        self._from_browser, from_browser = os.pipe()
        command = shlex.join([browser, *FLAGS, f"--window-size={width},{height}", f"--user-data-dir={profile}"])
        # The shell puts the pipe ends on the descriptors Chromium expects, then becomes Chromium.
        self.process = subprocess.Popen(
            ["bash", "-c", f"exec {command} --remote-debugging-pipe about:blank 3<&{to_browser} 4>&{from_browser}"],
            pass_fds=(to_browser, from_browser),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        os.close(to_browser)
        os.close(from_browser)
        self.timeout = timeout
        self._last_id = 0
        self._buffer = b""
        self._session: str | None = None

    def __enter__(self) -> DevTools:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def send(self, method: str, params: dict[str, Any] | None = None, *, browser: bool = False) -> dict[str, Any]:
        """Send one command (to the page unless ``browser``) and return its result."""
        self._last_id += 1
        message: dict[str, Any] = {"id": self._last_id, "method": method, "params": params or {}}
        if self._session and not browser:
            message["sessionId"] = self._session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        while True:
            while b"\0" in self._buffer:
                raw, self._buffer = self._buffer.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self._last_id:  # anything else is an event or an older reply
                    if "error" in reply:
                        raise RuntimeError(f"{method}: {reply['error']}")
                    return dict(reply["result"])
            ready, _, _ = select.select([self._from_browser], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                raise TimeoutError(f"no answer to {method} within {self.timeout} s")
            chunk = os.read(self._from_browser, 1 << 16)
            if not chunk:
                raise RuntimeError("the browser closed its DevTools pipe")
            self._buffer += chunk

    def open(self, url: str) -> None:
        """Open ``url`` in a new page that the next commands go to."""
        target = self.send("Target.createTarget", {"url": url}, browser=True)["targetId"]
        self._session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True}, browser=True)[
            "sessionId"
        ]

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page."""
        result = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True})
        return result["result"].get("value")

    def wait_for(self, expression: str, seconds: float = 30.0) -> Any:
        """Poll until the expression has a truthy value; return it."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            value = self.evaluate(expression)
            if value:
                return value
            time.sleep(0.1)
        raise TimeoutError(f"{expression} stayed false for {seconds} s")

    def box(self, element_id: str) -> dict[str, float]:
        """An element's bounding box in page coordinates [CSS px]: ``x``, ``y``, ``width``, ``height``."""
        script = f"JSON.stringify(document.getElementById({json.dumps(element_id)}).getBoundingClientRect())"
        return dict(json.loads(self.evaluate(script)))

    def click(self, x: float, y: float) -> None:
        """A left click (press and release) at page coordinates [CSS px]."""
        for kind in ("mousePressed", "mouseReleased"):
            self.send("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1})

    def screenshot(self) -> bytes:
        """The page as PNG bytes."""
        return base64.b64decode(self.send("Page.captureScreenshot", {"format": "png"})["data"])

    def close(self) -> None:
        """Close the browser (killed if it does not exit) and the pipe."""
        with contextlib.suppress(RuntimeError, TimeoutError, OSError):  # it may close before answering
            self.send("Browser.close", browser=True)
        try:
            self.process.wait(10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        os.close(self._to_browser)
        os.close(self._from_browser)
